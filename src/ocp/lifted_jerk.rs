//! The rest-node jerk with its third differences lifted into variables: the same discrete
//! problem as `min_jerk` in the reduced transcription, in a form Ipopt can solve to tight
//! tolerances on fine grids.
//!
//! For each rest-node jerk term (weight w, body point x) and each stencil s = -2..N-1 the
//! NLP gets three variables k_s (metres: the third difference itself) and three linear rows
//! in k (nonlinear in u through x(u_m)):
//!
//!   k_s - sum_m c_{sm} x(u_m) = 0,   c the integer stencil (-1, 3, -3, 1) with the rest
//!   nodes x_{-2} = x_{-1} = x_0, x_{N+1} = x_{N+2} = x_N merged in,
//!
//! and the term becomes w sum_s |k_s|^2 / dt^5, which equals w dt sum_s |j_s|^2 with
//! j_s = k_s / dt^3 wherever the rows hold. The feasible set and the objective on it are
//! those of the original problem, so both have the same minimisers.
//!
//! Why: computed from the positions, the third difference Delta^3 x ~ 60 D dt^3 / T^3 loses
//! all but |Delta^3 x| / |x| of the double precision (about 6e-7 of it at N = 400), so
//! the gradient of the jerk, and with it Ipopt's dual infeasibility, has a rounding floor
//! of eps |x| / |Delta^3 x| relative to its own scale (4e-7 at N = 400, 3e-6 at N = 800,
//! above tol = 1e-8). With k a variable the objective's gradient 2 w k / dt^5 is exact and
//! the cancellation moves into the rows, whose residuals are of the order eps |x| (about
//! 1e-17 m), far below constr_viol_tol.
//!
//! The wrapper owns a [`Transcription`] of the same problem whose criterion keeps the other
//! terms (or a zero placeholder) and appends the k variables after its variables and the
//! rows after its rows.
use super::criteria::{jerk_stencils, Context, CostTerm, Criterion, MinEffort, MinJerk};
use super::iterate::Iterate;
use super::problem::{OptimalControlProblem, ProblemError};
use super::transcription::Transcription;
use super::variables::Var;
use crate::ipopt::{Problem, Scaling};
use crate::mechanics::BodyPoint;
use nalgebra::Vector3;
use std::collections::HashMap;
use std::sync::Arc;

/// The lifted NLP of a problem whose criterion has rest-node jerk terms.
pub struct LiftedJerk {
    inner: Transcription,
    /// (weight, point) of each lifted term.
    terms: Vec<(f64, BodyPoint)>,
    /// Integer stencils: (node, coefficient) per s = -2..N-1.
    stencils: Vec<Vec<(usize, f64)>>,
    /// The joint coordinates each term's point depends on (its body's root path,
    /// increasing): its rows and Hessian blocks are handed to Ipopt on these only.
    term_dofs: Vec<Vec<usize>>,
    nx_inner: usize,
    m_inner: usize,
    dt: f64,
    inner_hessian_len: usize,
    inner_jacobian_len: usize,
    hessian_structure: Vec<(usize, usize)>,
    hessian_index: HashMap<(usize, usize), usize>,
    jacobian_structure: Vec<(usize, usize)>,
    start: Vec<f64>,
    objective_scale: f64,
    cache: Option<(Vec<f64>, Iterate)>,
}

/// Splits a criterion into its rest-node jerk terms (weight, point) and the others.
pub fn split_rest_jerk(criterion: &Criterion) -> (Vec<(f64, BodyPoint)>, Criterion) {
    let mut lifted = Vec::new();
    let mut rest = Vec::new();
    for (w, t) in &criterion.terms {
        match t.rest_jerk_point() {
            Some(p) => lifted.push((*w, p.clone())),
            None => rest.push((*w, t.clone())),
        }
    }
    (lifted, Criterion { terms: rest })
}

impl LiftedJerk {
    /// The lifted NLP of `problem` from `start`; an error when the criterion has no
    /// rest-node jerk term.
    pub fn new(problem: OptimalControlProblem, start: &Iterate) -> Result<Self, ProblemError> {
        problem.validate()?;
        let (terms, mut others) = split_rest_jerk(&problem.criterion);
        if terms.is_empty() {
            return Err(ProblemError::Invalid(
                "the lifted jerk formulation needs a min_jerk term".into(),
            ));
        }
        if others.terms.is_empty() {
            others.terms.push((0.0, Arc::new(MinEffort)));
        }
        let n = problem.intervals;
        let dt = problem.dt();
        let mut inner_problem = problem.clone();
        inner_problem.criterion = others;
        let inner = Transcription::new(inner_problem, start)?;
        let nx_inner = inner.num_variables();
        let m_inner = inner.num_constraints();
        let stencils = jerk_stencils(n, 1.0, true);
        let term_dofs = terms
            .iter()
            .map(|(_, p)| super::rotation_steps::ancestor_dofs(&inner.problem().system, p.body))
            .collect();
        let mut t = LiftedJerk {
            inner,
            terms,
            stencils,
            term_dofs,
            nx_inner,
            m_inner,
            dt,
            inner_hessian_len: 0,
            inner_jacobian_len: 0,
            hessian_structure: Vec::new(),
            hessian_index: HashMap::new(),
            jacobian_structure: Vec::new(),
            start: Vec::new(),
            objective_scale: 1.0,
            cache: None,
        };
        let mut x0 = vec![0.0; t.num_variables()];
        t.inner.initial_point(&mut x0[..nx_inner]);
        for (ti, (_, point)) in t.terms.iter().enumerate() {
            for (s, st) in t.stencils.iter().enumerate() {
                let k = st.iter().fold(Vector3::zeros(), |acc, &(m, c)| {
                    acc + point.position(start.nodes[m].q.as_slice()) * c
                });
                for c in 0..3 {
                    x0[t.k_index(ti, s, c)] = k[c];
                }
            }
        }
        t.start = x0;
        t.build_structures(start);
        let f0 = t.lifted_value(&t.start.clone()) + t.inner_objective_at_start();
        t.objective_scale = if f0.is_finite() && f0 > 1e-300 {
            1.0 / f0
        } else {
            1.0
        };
        Ok(t)
    }

    fn inner_objective_at_start(&mut self) -> f64 {
        let x = self.start[..self.nx_inner].to_vec();
        self.inner.objective(&x, true).unwrap_or(0.0)
    }

    /// Index of component c of k_s of lifted term `term`.
    fn k_index(&self, term: usize, s: usize, c: usize) -> usize {
        self.nx_inner + 3 * (term * self.stencils.len() + s) + c
    }

    /// Row of component c of stencil s of lifted term `term`.
    fn k_row(&self, term: usize, s: usize, c: usize) -> usize {
        self.m_inner + 3 * (term * self.stencils.len() + s) + c
    }

    /// The reduced transcription inside (its variables come first in x).
    pub fn inner(&self) -> &Transcription {
        &self.inner
    }

    /// The trajectory at x.
    pub fn iterate(&self, x: &[f64]) -> Iterate {
        self.inner.iterate(&x[..self.nx_inner])
    }

    fn lifted_value(&self, x: &[f64]) -> f64 {
        let inv = 1.0 / self.dt.powi(5);
        let mut f = 0.0;
        for (ti, (w, _)) in self.terms.iter().enumerate() {
            let a = self.k_index(ti, 0, 0);
            let b = self.k_index(ti, self.stencils.len() - 1, 2) + 1;
            f += w * inv * x[a..b].iter().map(|v| v * v).sum::<f64>();
        }
        f
    }

    fn cached(&mut self, x: &[f64]) {
        let fresh = self.cache.as_ref().is_none_or(|(cx, _)| cx.as_slice() != x);
        if fresh {
            let it = self.iterate(x);
            self.cache = Some((x.to_vec(), it));
        }
    }

    fn u_index(&self, var: Var) -> Option<usize> {
        self.inner.layout().index(var)
    }

    fn build_structures(&mut self, start: &Iterate) {
        let mut jac = self.inner.jacobian_structure();
        self.inner_jacobian_len = jac.len();
        for ti in 0..self.terms.len() {
            for (s, st) in self.stencils.iter().enumerate() {
                for c in 0..3 {
                    let row = self.k_row(ti, s, c);
                    jac.push((row, self.k_index(ti, s, c)));
                    for &(m, _) in st {
                        for &i in &self.term_dofs[ti] {
                            if let Some(j) = self.u_index(Var::U(m, i)) {
                                jac.push((row, j));
                            }
                        }
                    }
                }
            }
        }
        self.jacobian_structure = jac;
        let inner_h = self.inner.hessian_structure();
        self.inner_hessian_len = inner_h.len();
        let mut index: HashMap<(usize, usize), usize> = HashMap::new();
        let mut entries = Vec::with_capacity(inner_h.len());
        for (k, e) in inner_h.into_iter().enumerate() {
            index.entry(e).or_insert(k);
            entries.push(e);
        }
        let mut push = |e: (usize, usize), entries: &mut Vec<(usize, usize)>| {
            if let std::collections::hash_map::Entry::Vacant(v) = index.entry(e) {
                v.insert(entries.len());
                entries.push(e);
            }
        };
        for dofs in &self.term_dofs {
            for m in 0..start.nodes.len() {
                for (x, &i) in dofs.iter().enumerate() {
                    for &j in &dofs[..=x] {
                        if let (Some(a), Some(b)) =
                            (self.u_index(Var::U(m, i)), self.u_index(Var::U(m, j)))
                        {
                            push((a.max(b), a.min(b)), &mut entries);
                        }
                    }
                }
            }
        }
        for ti in 0..self.terms.len() {
            for s in 0..self.stencils.len() {
                for c in 0..3 {
                    let k = self.k_index(ti, s, c);
                    push((k, k), &mut entries);
                }
            }
        }
        self.hessian_structure = entries;
        self.hessian_index = index;
    }
}

impl Problem for LiftedJerk {
    fn num_variables(&self) -> usize {
        self.nx_inner + 3 * self.terms.len() * self.stencils.len()
    }

    fn num_constraints(&self) -> usize {
        self.m_inner + 3 * self.terms.len() * self.stencils.len()
    }

    fn variable_bounds(&self, x_l: &mut [f64], x_u: &mut [f64]) {
        let n = self.nx_inner;
        self.inner.variable_bounds(&mut x_l[..n], &mut x_u[..n]);
        x_l[n..].fill(f64::NEG_INFINITY);
        x_u[n..].fill(f64::INFINITY);
    }

    fn constraint_bounds(&self, g_l: &mut [f64], g_u: &mut [f64]) {
        let m = self.m_inner;
        self.inner.constraint_bounds(&mut g_l[..m], &mut g_u[..m]);
        g_l[m..].fill(0.0);
        g_u[m..].fill(0.0);
    }

    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.start);
    }

    fn objective(&mut self, x: &[f64], new_x: bool) -> Option<f64> {
        let f = self.inner.objective(&x[..self.nx_inner], new_x)?;
        Some(f + self.lifted_value(x))
    }

    fn objective_gradient(&mut self, x: &[f64], new_x: bool, grad: &mut [f64]) -> bool {
        let n = self.nx_inner;
        if !self
            .inner
            .objective_gradient(&x[..n], new_x, &mut grad[..n])
        {
            return false;
        }
        grad[n..].fill(0.0);
        let inv = 2.0 / self.dt.powi(5);
        for (ti, (w, _)) in self.terms.iter().enumerate() {
            for s in 0..self.stencils.len() {
                for c in 0..3 {
                    let k = self.k_index(ti, s, c);
                    grad[k] = w * inv * x[k];
                }
            }
        }
        true
    }

    fn constraints(&mut self, x: &[f64], new_x: bool, g: &mut [f64]) -> bool {
        let m = self.m_inner;
        if !self
            .inner
            .constraints(&x[..self.nx_inner], new_x, &mut g[..m])
        {
            return false;
        }
        self.cached(x);
        let it = &self.cache.as_ref().expect("cached").1;
        for (ti, (_, point)) in self.terms.iter().enumerate() {
            let xs: Vec<Vector3<f64>> = it
                .nodes
                .iter()
                .map(|node| point.position(node.q.as_slice()))
                .collect();
            for (s, st) in self.stencils.iter().enumerate() {
                let d3 = st
                    .iter()
                    .fold(Vector3::zeros(), |acc, &(mm, c)| acc + xs[mm] * c);
                for c in 0..3 {
                    g[self.k_row(ti, s, c)] = x[self.k_index(ti, s, c)] - d3[c];
                }
            }
        }
        true
    }

    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.jacobian_structure.clone()
    }

    fn jacobian_values(&mut self, x: &[f64], new_x: bool, values: &mut [f64]) -> bool {
        let inner_len = self.inner_jacobian_len;
        if !self
            .inner
            .jacobian_values(&x[..self.nx_inner], new_x, &mut values[..inner_len])
        {
            return false;
        }
        self.cached(x);
        let it = &self.cache.as_ref().expect("cached").1;
        let mut k = inner_len;
        for ((_, point), dofs) in self.terms.iter().zip(&self.term_dofs) {
            let dx: Vec<nalgebra::DMatrix<f64>> =
                it.nodes.iter().map(|node| point.jacobian(node)).collect();
            for st in &self.stencils {
                for c in 0..3 {
                    values[k] = 1.0;
                    k += 1;
                    for &(m, coef) in st {
                        if !self.has_node(m) {
                            continue;
                        }
                        for &i in dofs {
                            values[k] = -coef * dx[m][(c, i)];
                            k += 1;
                        }
                    }
                }
            }
        }
        k == values.len()
    }

    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hessian_structure.clone()
    }

    fn hessian_values(
        &mut self,
        x: &[f64],
        new_x: bool,
        obj_factor: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> bool {
        let (n, m, h) = (self.nx_inner, self.m_inner, self.inner_hessian_len);
        values.fill(0.0);
        if !self
            .inner
            .hessian_values(&x[..n], new_x, obj_factor, &lambda[..m], &mut values[..h])
        {
            return false;
        }
        self.cached(x);
        let it = &self.cache.as_ref().expect("cached").1;
        let inv = 2.0 / self.dt.powi(5);
        for (ti, (w, point)) in self.terms.iter().enumerate() {
            // Row (s, c) contributes -lambda_{sc} c_{sm} D^2 x_c(u_m) at every node m.
            let mut weight = vec![Vector3::zeros(); it.nodes.len()];
            for (s, st) in self.stencils.iter().enumerate() {
                for &(mm, coef) in st {
                    for c in 0..3 {
                        weight[mm][c] -= lambda[self.k_row(ti, s, c)] * coef;
                    }
                }
                for c in 0..3 {
                    let k = self.k_index(ti, s, c);
                    values[self.hessian_index[&(k, k)]] += obj_factor * w * inv;
                }
            }
            for (mm, wv) in weight.iter().enumerate() {
                if !self.has_node(mm) {
                    continue;
                }
                let block = point.hessian_contracted(&it.nodes[mm], wv);
                let dofs = &self.term_dofs[ti];
                for (x, &i) in dofs.iter().enumerate() {
                    for &j in &dofs[..=x] {
                        let a = self.u_index(Var::U(mm, i)).expect("a variable node");
                        let b = self.u_index(Var::U(mm, j)).expect("a variable node");
                        values[self.hessian_index[&(a.max(b), a.min(b))]] += block[(i, j)];
                    }
                }
            }
        }
        true
    }

    fn scaling(&self) -> Option<Scaling> {
        let inner = self.inner.scaling()?;
        let mut rows = inner.constraints.unwrap_or_else(|| vec![1.0; self.m_inner]);
        let target = self.inner.scaling_factors().target;
        rows.resize(self.num_constraints(), target);
        // k_s ~ dt^3 j_s is tiny and its curvature huge (see `k_scales`).
        let mut variables = inner.variables.unwrap_or_else(|| vec![1.0; self.nx_inner]);
        variables.extend(self.k_scales());
        Some(Scaling {
            objective: self.objective_scale,
            variables: Some(variables),
            constraints: Some(rows),
        })
    }
}

impl LiftedJerk {
    /// The variable factors of the scaled solve: the transcription's (torques by
    /// 1/tau_ref) and those of the lifted differences (see `k_scales`).
    pub fn variable_scaling(&self) -> Vec<f64> {
        let mut d = self.inner.variable_scaling();
        d.extend(self.k_scales());
        d
    }

    /// The lifted variables' factors, one per term: d_k = sqrt(2 |w| s_f / dt^5), which
    /// makes the scaled objective's curvature in k~ = d_k k exactly 1, so that the KKT
    /// matrix stays balanced on fine grids (unscaled, 2 w s_f / dt^5 reaches 1e14). s_f is
    /// the objective factor (1/|J(x_0)|), so d_k is a magnitude of the problem itself: the
    /// same physical problem in other units or sizes is the same scaled NLP (k scales as a
    /// length, d_k as its inverse). Where that is not a positive number (w = 0), the third
    /// difference L (dt/T)^3 of a movement over the system's size L gives it.
    fn k_scales(&self) -> Vec<f64> {
        let fallback = {
            let steps = self.dt / self.inner.problem().duration;
            1.0 / (self.inner.scaling_factors().reference_length * steps.powi(3))
        };
        let per_term = 3 * self.stencils.len();
        let mut d = Vec::with_capacity(per_term * self.terms.len());
        for (w, _) in &self.terms {
            let f = (2.0 * w.abs() * self.objective_scale / self.dt.powi(5)).sqrt();
            let f = if f.is_finite() && f > 0.0 {
                f
            } else {
                fallback
            };
            d.extend(std::iter::repeat_n(f, per_term));
        }
        d
    }

    fn has_node(&self, m: usize) -> bool {
        self.u_index(Var::U(m, 0)).is_some()
    }

    /// The criterion's value on the trajectory at x (the jerk from the positions).
    pub fn criterion_value(&self, x: &[f64]) -> f64 {
        let it = self.iterate(x);
        let ctx = Context {
            system: &self.inner.problem().system,
            dynamics: self.inner.dynamics(),
        };
        self.terms
            .iter()
            .map(|(w, p)| w * MinJerk::with_rest_nodes(p.clone()).value(&ctx, &it))
            .sum::<f64>()
            + self.inner.problem().criterion.value(&ctx, &it)
    }
}
