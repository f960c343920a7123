//! The muscle-driven NLP: the torque transcription, its net joint torques tied to the
//! muscles by equality rows, with activations, excitations and reserves appended.
//!
//! This solves the spec's problem (tau eliminated) with tau_n kept as variables: the NLP
//! is larger by N d variables and N d rows (906 x 611 instead of 756 x 461 for the finger
//! at N = 50) and its solutions are the same.
use super::layout::MuscleLayout;
use super::problem::MuscleDrivenProblem;
use super::state::MuscleState;
use crate::ipopt::{Problem, Scaling};
use crate::ocp::criteria::MinEffort;
use crate::ocp::iterate::Iterate;
use crate::ocp::problem::ProblemError;
use crate::ocp::transcription::Transcription;
use crate::ocp::variables::Var;
use crate::ocp::Criterion;
use std::collections::HashMap;
use std::sync::Arc;

/// The muscle-driven DMOCC NLP.
pub struct MuscleDrivenNlp {
    problem: MuscleDrivenProblem,
    inner: Transcription,
    layout: MuscleLayout,
    inner_jacobian: usize,
    jacobian_structure: Vec<(usize, usize)>,
    inner_hessian: usize,
    hessian_structure: Vec<(usize, usize)>,
    hessian_index: HashMap<(usize, usize), usize>,
    start: Vec<f64>,
    objective_scale: f64,
    reference_torque: f64,
    use_scaling: bool,
}

impl MuscleDrivenNlp {
    /// Transcribes `problem` from the trajectory `start` (u_n, tau_n) and the muscle state
    /// `muscles` (a_n, e_n, rho_n).
    pub fn new(
        problem: MuscleDrivenProblem,
        start: &Iterate,
        muscles: &MuscleState,
    ) -> Result<Self, ProblemError> {
        problem.validate()?;
        let mut base = problem.base.clone();
        base.torque_bounds = vec![(f64::NEG_INFINITY, f64::INFINITY); base.dofs()];
        if base.criterion.terms.is_empty() {
            base.criterion = Criterion {
                terms: vec![(0.0, Arc::new(MinEffort))],
            };
        }
        let inner = Transcription::new(base, start)?;
        let n = problem.base.intervals;
        if muscles.a.len() != n + 1 || muscles.e.len() != n {
            return Err(ProblemError::Invalid(format!(
                "the starting muscle state has {} activation nodes and {} excitation intervals, the problem {} and {n}",
                muscles.a.len(),
                muscles.e.len(),
                n + 1
            )));
        }
        let layout = MuscleLayout {
            dofs: problem.base.dofs(),
            intervals: n,
            muscles: problem.muscles.len(),
            base_variables: inner.layout().len(),
            base_rows: inner.num_constraints(),
            reserves: problem.reserves.is_some(),
        };
        let reference_torque = inner.scaling_factors().reference_torque;
        let mut t = MuscleDrivenNlp {
            problem,
            inner,
            layout,
            inner_jacobian: 0,
            jacobian_structure: Vec::new(),
            inner_hessian: 0,
            hessian_structure: Vec::new(),
            hessian_index: HashMap::new(),
            start: Vec::new(),
            objective_scale: 1.0,
            reference_torque,
            use_scaling: true,
        };
        let mut x0 = vec![0.0; t.layout.variables()];
        start.to_x(t.inner.layout(), &mut x0[..t.layout.base_variables]);
        muscles.to_x(&t.layout, &mut x0);
        t.start = x0.clone();
        let mut jac = t.inner.jacobian_structure();
        t.inner_jacobian = jac.len();
        t.emit_jacobian(&x0, &mut |r, c, _| jac.push((r, c)));
        t.jacobian_structure = jac;
        let hess = t.inner.hessian_structure();
        t.inner_hessian = hess.len();
        let mut index: HashMap<(usize, usize), usize> =
            hess.iter().enumerate().map(|(k, &e)| (e, k)).collect();
        let mut entries = hess;
        let lambda = vec![1.0; t.layout.rows()];
        t.emit_hessian(&x0, 1.0, &lambda, &mut |i, j, _| {
            let key = (i.max(j), i.min(j));
            if let std::collections::hash_map::Entry::Vacant(v) = index.entry(key) {
                v.insert(entries.len());
                entries.push(key);
            }
        });
        t.hessian_structure = entries;
        t.hessian_index = index;
        t.objective_scale = t.automatic_objective_scale(&x0);
        Ok(t)
    }

    /// Turns the automatic scaling off (derivative checks in physical units).
    pub fn without_scaling(mut self) -> Self {
        self.use_scaling = false;
        self.inner = self.inner.without_scaling();
        self
    }

    /// The problem.
    pub fn problem(&self) -> &MuscleDrivenProblem {
        &self.problem
    }

    /// The torque transcription inside.
    pub fn torque_transcription(&self) -> &Transcription {
        &self.inner
    }

    /// Where the muscle variables and rows are.
    pub fn layout(&self) -> &MuscleLayout {
        &self.layout
    }

    /// The starting point.
    pub fn start(&self) -> &[f64] {
        &self.start
    }

    /// The trajectory (u_n, tau_n) at x.
    pub fn iterate(&self, x: &[f64]) -> Iterate {
        self.inner.iterate(&x[..self.layout.base_variables])
    }

    /// The muscle state at x.
    pub fn muscle_state(&self, x: &[f64]) -> MuscleState {
        MuscleState::from_x(&self.layout, x)
    }

    /// u_0..u_N at x (u_0 from the problem when fixed).
    fn joint_angles(&self, x: &[f64]) -> Vec<Vec<f64>> {
        let (d, n) = (self.layout.dofs, self.layout.intervals);
        (0..=n)
            .map(|k| {
                (0..d)
                    .map(|i| match self.inner.layout().index(Var::U(k, i)) {
                        Some(j) => x[j],
                        None => self.problem.base.initial.u[i],
                    })
                    .collect()
            })
            .collect()
    }

    fn u_index(&self, n: usize, i: usize) -> Option<usize> {
        self.inner.layout().index(Var::U(n, i))
    }

    fn tau_index(&self, n: usize, i: usize) -> usize {
        self.inner
            .layout()
            .index(Var::Tau(n, i))
            .expect("torques are variables")
    }

    /// The residuals of the appended rows (torque, activation, initial), unscaled, in row
    /// order.
    pub fn muscle_residuals(&self, x: &[f64]) -> Vec<f64> {
        let l = &self.layout;
        let dt = self.problem.base.dt();
        let u = self.joint_angles(x);
        let s = self.muscle_state(x);
        let set = &self.problem.muscles;
        let mut g = vec![0.0; l.rows() - l.base_rows];
        for n in 0..l.intervals {
            let q = set.interval_net_force(&u[n], &u[n + 1], &s.a[n], &s.a[n + 1], dt);
            for j in 0..l.dofs {
                g[l.torque_row(n, j) - l.base_rows] = x[self.tau_index(n, j)] - q[j] - s.rho[n][j];
            }
            for m in 0..l.muscles {
                g[l.activation_row(n, m) - l.base_rows] =
                    set.activation
                        .midpoint_residual(dt, s.a[n][m], s.a[n + 1][m], s.e[n][m]);
            }
        }
        for m in 0..l.muscles {
            g[l.initial_row(m) - l.base_rows] = s.a[0][m] - s.e[0][m];
        }
        g
    }

    /// Emits (row, column, value) of the appended rows' Jacobian entries in a fixed order.
    // Muscles index several per-muscle arrays at once.
    #[allow(clippy::needless_range_loop)]
    fn emit_jacobian(&self, x: &[f64], emit: &mut dyn FnMut(usize, usize, f64)) {
        let l = &self.layout;
        let d = l.dofs;
        let dt = self.problem.base.dt();
        let u = self.joint_angles(x);
        let s = self.muscle_state(x);
        let set = &self.problem.muscles;
        for n in 0..l.intervals {
            // d(tau - sum Q - rho)/d(u_n, u_{n+1}): dense d x 2d, summed over muscles.
            let mut du = vec![vec![0.0; 2 * d]; d];
            let mut da = vec![vec![(0.0, 0.0); l.muscles]; d];
            for m in 0..l.muscles {
                let vars = set.variables(m);
                let k = vars.crossed.len();
                let (_, jac) =
                    set.interval_jacobian(m, &u[n], &u[n + 1], s.a[n][m], s.a[n + 1][m], dt);
                for j in 0..d {
                    for (c, &i) in vars.crossed.iter().enumerate() {
                        du[j][i] -= jac[(j, c)];
                        du[j][d + i] -= jac[(j, k + c)];
                    }
                    da[j][m] = (-jac[(j, 2 * k)], -jac[(j, 2 * k + 1)]);
                }
            }
            for j in 0..d {
                let row = l.torque_row(n, j);
                emit(row, self.tau_index(n, j), 1.0);
                for i in 0..d {
                    if let Some(c) = self.u_index(n, i) {
                        emit(row, c, du[j][i]);
                    }
                    if let Some(c) = self.u_index(n + 1, i) {
                        emit(row, c, du[j][d + i]);
                    }
                }
                for m in 0..l.muscles {
                    if set.muscles[m].path.crosses(j) {
                        emit(row, l.activation(n, m), da[j][m].0);
                        emit(row, l.activation(n + 1, m), da[j][m].1);
                    }
                }
                if l.reserves {
                    emit(row, l.reserve(n, j), -1.0);
                }
            }
            for m in 0..l.muscles {
                let row = l.activation_row(n, m);
                let (_, g, _) =
                    set.activation
                        .midpoint_derivatives(dt, s.a[n][m], s.a[n + 1][m], s.e[n][m]);
                emit(row, l.activation(n, m), g[0]);
                emit(row, l.activation(n + 1, m), g[1]);
                emit(row, l.excitation(n, m), g[2]);
            }
        }
        for m in 0..l.muscles {
            emit(l.initial_row(m), l.activation(0, m), 1.0);
            emit(l.initial_row(m), l.excitation(0, m), -1.0);
        }
    }

    /// Emits (i, j, value) of sigma Hess J + sum lambda Hess g over the appended parts
    /// (muscle criteria, reserve penalty, torque and activation rows); each unordered pair
    /// of variables at most once per call site, i and j in any order.
    fn emit_hessian(
        &self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        emit: &mut dyn FnMut(usize, usize, f64),
    ) {
        let l = &self.layout;
        let d = l.dofs;
        let dt = self.problem.base.dt();
        let u = self.joint_angles(x);
        let s = self.muscle_state(x);
        let set = &self.problem.muscles;
        for t in &self.problem.muscle_terms {
            t.add_hessian(l, dt, &s, sigma * t.weight, emit);
        }
        if let Some(r) = &self.problem.reserves {
            for n in 0..l.intervals {
                for j in 0..d {
                    let i = l.reserve(n, j);
                    emit(i, i, sigma * 2.0 * r.weight * dt);
                }
            }
        }
        for n in 0..l.intervals {
            let mu: Vec<f64> = (0..d).map(|j| -lambda[l.torque_row(n, j)]).collect();
            for m in 0..l.muscles {
                let vars = set.variables(m);
                let k = vars.crossed.len();
                let h =
                    set.interval_hessian(m, &u[n], &u[n + 1], s.a[n][m], s.a[n + 1][m], dt, &mu);
                let index = |c: usize| -> Option<usize> {
                    if c < k {
                        self.u_index(n, vars.crossed[c])
                    } else if c < 2 * k {
                        self.u_index(n + 1, vars.crossed[c - k])
                    } else if c == 2 * k {
                        Some(l.activation(n, m))
                    } else {
                        Some(l.activation(n + 1, m))
                    }
                };
                for a in 0..2 * k + 2 {
                    for b in 0..=a {
                        if let (Some(i), Some(j)) = (index(a), index(b)) {
                            emit(i, j, h[(a, b)]);
                        }
                    }
                }
            }
            for m in 0..l.muscles {
                let lam = lambda[l.activation_row(n, m)];
                let (_, _, h) =
                    set.activation
                        .midpoint_derivatives(dt, s.a[n][m], s.a[n + 1][m], s.e[n][m]);
                let idx = [
                    l.activation(n, m),
                    l.activation(n + 1, m),
                    l.excitation(n, m),
                ];
                for a in 0..3 {
                    for b in 0..=a {
                        emit(idx[a], idx[b], lam * h[a][b]);
                    }
                }
            }
        }
    }

    /// The appended objective: sum of the muscle terms and the reserve penalty.
    pub fn muscle_objective(&self, x: &[f64]) -> f64 {
        let s = self.muscle_state(x);
        let dt = self.problem.base.dt();
        let mut j: f64 = self
            .problem
            .muscle_terms
            .iter()
            .map(|t| t.weight * t.value(dt, &s))
            .sum();
        if let Some(r) = &self.problem.reserves {
            j += r.penalty(dt, &s);
        }
        j
    }

    fn add_muscle_gradient(&self, x: &[f64], grad: &mut [f64]) {
        let s = self.muscle_state(x);
        let dt = self.problem.base.dt();
        for t in &self.problem.muscle_terms {
            t.add_gradient(&self.layout, dt, &s, t.weight, grad);
        }
        if let Some(r) = &self.problem.reserves {
            for n in 0..self.layout.intervals {
                for j in 0..self.layout.dofs {
                    grad[self.layout.reserve(n, j)] += 2.0 * r.weight * dt * s.rho[n][j];
                }
            }
        }
    }

    /// 1 / max(|J(x_0)|, max_i |dJ/dx_i(x_0)| s_i) with s_i = tau_ref for torques and
    /// reserves, 1 for angles, activations and excitations.
    fn automatic_objective_scale(&mut self, x0: &[f64]) -> f64 {
        let f0 = self.objective(x0, true).unwrap_or(f64::NAN).abs();
        let mut grad = vec![0.0; self.layout.variables()];
        self.objective_gradient(x0, true, &mut grad);
        let tau_from = self.inner.layout().u_count();
        let l = &self.layout;
        let sensitivity = grad
            .iter()
            .enumerate()
            .map(|(i, g)| {
                let torque = (tau_from..l.base_variables).contains(&i)
                    || (l.reserves && i >= l.reserve(0, 0));
                g.abs() * if torque { self.reference_torque } else { 1.0 }
            })
            .fold(0.0f64, f64::max);
        let f_ref = f0.max(sensitivity);
        if f_ref.is_finite() && f_ref > 1e-300 {
            1.0 / f_ref
        } else {
            1.0
        }
    }
}

impl Problem for MuscleDrivenNlp {
    fn num_variables(&self) -> usize {
        self.layout.variables()
    }

    fn num_constraints(&self) -> usize {
        self.layout.rows()
    }

    fn variable_bounds(&self, x_l: &mut [f64], x_u: &mut [f64]) {
        let l = &self.layout;
        self.inner
            .variable_bounds(&mut x_l[..l.base_variables], &mut x_u[..l.base_variables]);
        let (alo, ahi) = self.problem.activation_bounds;
        let (elo, ehi) = self.problem.excitation_bounds;
        for m in 0..l.muscles {
            for n in 0..=l.intervals {
                x_l[l.activation(n, m)] = alo;
                x_u[l.activation(n, m)] = ahi;
            }
            for n in 0..l.intervals {
                x_l[l.excitation(n, m)] = elo;
                x_u[l.excitation(n, m)] = ehi;
            }
        }
        if let Some(r) = &self.problem.reserves {
            for n in 0..l.intervals {
                for j in 0..l.dofs {
                    x_l[l.reserve(n, j)] = -r.bound;
                    x_u[l.reserve(n, j)] = r.bound;
                }
            }
        }
    }

    fn constraint_bounds(&self, g_l: &mut [f64], g_u: &mut [f64]) {
        let b = self.layout.base_rows;
        self.inner.constraint_bounds(&mut g_l[..b], &mut g_u[..b]);
        g_l[b..].fill(0.0);
        g_u[b..].fill(0.0);
    }

    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.start);
    }

    fn objective(&mut self, x: &[f64], new_x: bool) -> Option<f64> {
        let b = self.layout.base_variables;
        let base = self.inner.objective(&x[..b], new_x)?;
        Some(base + self.muscle_objective(x))
    }

    fn objective_gradient(&mut self, x: &[f64], new_x: bool, grad: &mut [f64]) -> bool {
        let b = self.layout.base_variables;
        if !self
            .inner
            .objective_gradient(&x[..b], new_x, &mut grad[..b])
        {
            return false;
        }
        grad[b..].fill(0.0);
        self.add_muscle_gradient(x, grad);
        true
    }

    fn constraints(&mut self, x: &[f64], new_x: bool, g: &mut [f64]) -> bool {
        let (b, r) = (self.layout.base_variables, self.layout.base_rows);
        if !self.inner.constraints(&x[..b], new_x, &mut g[..r]) {
            return false;
        }
        g[r..].copy_from_slice(&self.muscle_residuals(x));
        true
    }

    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.jacobian_structure.clone()
    }

    fn jacobian_values(&mut self, x: &[f64], new_x: bool, values: &mut [f64]) -> bool {
        let b = self.layout.base_variables;
        let k0 = self.inner_jacobian;
        if !self
            .inner
            .jacobian_values(&x[..b], new_x, &mut values[..k0])
        {
            return false;
        }
        let mut k = k0;
        self.emit_jacobian(x, &mut |_, _, v| {
            values[k] = v;
            k += 1;
        });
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
        let (b, r, h) = (
            self.layout.base_variables,
            self.layout.base_rows,
            self.inner_hessian,
        );
        if !self
            .inner
            .hessian_values(&x[..b], new_x, obj_factor, &lambda[..r], &mut values[..h])
        {
            return false;
        }
        values[h..].fill(0.0);
        let index = &self.hessian_index;
        let mut add = |i: usize, j: usize, v: f64| {
            values[index[&(i.max(j), i.min(j))]] += v;
        };
        self.emit_hessian(x, obj_factor, lambda, &mut add);
        true
    }

    fn scaling(&self) -> Option<Scaling> {
        if !self.use_scaling {
            return None;
        }
        let l = &self.layout;
        let mut rows = self
            .inner
            .scaling()
            .and_then(|s| s.constraints)
            .unwrap_or_else(|| vec![1.0; l.base_rows]);
        let dt = self.problem.base.dt();
        rows.extend(std::iter::repeat_n(
            1.0 / self.reference_torque,
            l.intervals * l.dofs,
        ));
        rows.extend(std::iter::repeat_n(dt, l.intervals * l.muscles));
        rows.extend(std::iter::repeat_n(1.0, l.muscles));
        Some(Scaling {
            objective: self.objective_scale,
            variables: None,
            constraints: Some(rows),
        })
    }
}
