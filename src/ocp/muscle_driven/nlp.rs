//! The muscle-driven NLP: the torque transcription, its net joint torques tied to the
//! muscles by equality rows, with activations, excitations and reserves appended.
//!
//! This solves the spec's problem (tau eliminated) with tau_n kept as variables: the NLP
//! is larger by N d variables and N d rows (906 x 611 instead of 756 x 461 for the finger
//! at N = 50) and its solutions are the same.
//!
//! The torque transcription is the reduced one (joint angles u_n) or the redundant one
//! (director coordinates q_n, u_n = theta(q_n) read back from the directors): see
//! [`Skeleton`]. The muscle rows are the same functions of u_n either way; their
//! derivatives in the variables follow by the chain rule,
//! d tau/dx = dtau/du du/dx and
//! d^2 (mu . tau)/dx^2 = du/dx^T [d^2 (mu . tau)/du^2] du/dx + sum_i d(mu . tau)/du_i d^2 u_i/dx^2.
use super::layout::MuscleLayout;
use super::problem::MuscleDrivenProblem;
use super::skeleton::Skeleton;
use super::state::MuscleState;
use crate::ipopt::{Problem, Scaling};
use crate::ocp::criteria::MinEffort;
use crate::ocp::iterate::Iterate;
use crate::ocp::problem::ProblemError;
use crate::ocp::redundant::AngleMap;
use crate::ocp::solve::TranscriptionKind;
use crate::ocp::Criterion;
use nalgebra::DMatrix;
use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;

/// The muscle-driven DMOCC NLP.
pub struct MuscleDrivenNlp {
    problem: MuscleDrivenProblem,
    inner: Skeleton,
    layout: MuscleLayout,
    inner_jacobian: usize,
    jacobian_structure: Vec<(usize, usize)>,
    inner_hessian: usize,
    hessian_structure: Vec<(usize, usize)>,
    hessian_index: HashMap<(usize, usize), usize>,
    /// The (key, entry) of every emission of [`MuscleDrivenNlp::emit_hessian`], in its
    /// order: an emission in that order costs one comparison instead of a hash lookup.
    hessian_sequence: Vec<((usize, usize), usize)>,
    start: Vec<f64>,
    objective_scale: f64,
    reference_torque: f64,
    use_scaling: bool,
}

impl MuscleDrivenNlp {
    /// Transcribes `problem` on the reduced transcription from the trajectory `start`
    /// (u_n, tau_n) and the muscle state `muscles` (a_n, e_n, rho_n).
    pub fn new(
        problem: MuscleDrivenProblem,
        start: &Iterate,
        muscles: &MuscleState,
    ) -> Result<Self, ProblemError> {
        Self::with_transcription(problem, start, muscles, TranscriptionKind::Reduced)
    }

    /// Transcribes `problem` on the given torque transcription (reduced or redundant).
    pub fn with_transcription(
        problem: MuscleDrivenProblem,
        start: &Iterate,
        muscles: &MuscleState,
        kind: TranscriptionKind,
    ) -> Result<Self, ProblemError> {
        problem.validate()?;
        let mut base = problem.base.clone();
        base.torque_bounds = vec![(f64::NEG_INFINITY, f64::INFINITY); base.dofs()];
        if base.criterion.terms.is_empty() {
            base.criterion = Criterion {
                terms: vec![(0.0, Arc::new(MinEffort))],
            };
        }
        let inner = Skeleton::new(kind, base, start)?;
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
            base_variables: inner.nlp().num_variables(),
            base_rows: inner.nlp().num_constraints(),
            reserves: problem.reserves.is_some(),
        };
        let reference_torque = inner.reference_torque();
        let mut t = MuscleDrivenNlp {
            problem,
            inner,
            layout,
            inner_jacobian: 0,
            jacobian_structure: Vec::new(),
            inner_hessian: 0,
            hessian_structure: Vec::new(),
            hessian_index: HashMap::new(),
            hessian_sequence: Vec::new(),
            start: Vec::new(),
            objective_scale: 1.0,
            reference_torque,
            use_scaling: true,
        };
        let mut x0 = vec![0.0; t.layout.variables()];
        x0[..t.layout.base_variables].copy_from_slice(&t.inner.to_x(start));
        muscles.to_x(&t.layout, &mut x0);
        t.start = x0.clone();
        let mut jac = t.inner.nlp().jacobian_structure();
        t.inner_jacobian = jac.len();
        t.emit_jacobian(&x0, &mut |r, c, _| jac.push((r, c)));
        t.jacobian_structure = jac;
        let hess = t.inner.nlp().hessian_structure();
        t.inner_hessian = hess.len();
        let mut index: HashMap<(usize, usize), usize> =
            hess.iter().enumerate().map(|(k, &e)| (e, k)).collect();
        let mut entries = hess;
        let lambda = vec![1.0; t.layout.rows()];
        let mut sequence = Vec::new();
        t.emit_hessian(&x0, 1.0, &lambda, &mut |i, j, _| {
            let key = (i.max(j), i.min(j));
            let next = entries.len();
            let k = *index.entry(key).or_insert(next);
            if k == next {
                entries.push(key);
            }
            sequence.push((key, k));
        });
        t.hessian_structure = entries;
        t.hessian_index = index;
        t.hessian_sequence = sequence;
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
    pub fn skeleton(&self) -> &Skeleton {
        &self.inner
    }

    /// Which torque transcription this is.
    pub fn transcription(&self) -> TranscriptionKind {
        self.inner.kind()
    }

    /// The skeleton's criterion (torque and kinematic terms) at x.
    pub fn skeleton_objective(&self, x: &[f64]) -> f64 {
        self.inner.criterion_value(&x[..self.layout.base_variables])
    }

    /// Where the muscle variables and rows are.
    pub fn layout(&self) -> &MuscleLayout {
        &self.layout
    }

    /// Every row group (first row, count, kind) in row order: the torque transcription's,
    /// then `torque` (tau_n - sum_m r_m F_m - rho_n = 0, N d rows), `activation` (the
    /// midpoint rows, N M) and `initial_activation` (a_0 - e_0 = 0, M).
    pub fn row_groups(&self) -> Vec<(usize, usize, &'static str)> {
        let l = &self.layout;
        let mut out = self.inner.row_groups();
        out.push((l.torque_row(0, 0), l.intervals * l.dofs, "torque"));
        out.push((
            l.activation_row(0, 0),
            l.intervals * l.muscles,
            "activation",
        ));
        out.push((l.initial_row(0), l.muscles, "initial_activation"));
        out
    }

    /// The starting point.
    pub fn start(&self) -> &[f64] {
        &self.start
    }

    /// The trajectory (u_n, tau_n) at x (joint angles read back from the directors on the
    /// redundant transcription).
    pub fn iterate(&self, x: &[f64]) -> Iterate {
        self.inner.iterate(&x[..self.layout.base_variables])
    }

    /// The muscle state at x.
    pub fn muscle_state(&self, x: &[f64]) -> MuscleState {
        MuscleState::from_x(&self.layout, x)
    }

    /// u_0..u_N at x as functions of the variables (u_0 from the problem when fixed), with
    /// their Hessians when `second`.
    fn coordinate_maps(&self, x: &[f64], second: bool) -> Vec<Vec<AngleMap>> {
        let b = &x[..self.layout.base_variables];
        (0..=self.layout.intervals)
            .map(|k| self.inner.coordinates(b, k, second))
            .collect()
    }

    /// u_0..u_N at x.
    fn joint_angles(&self, x: &[f64]) -> Vec<Vec<f64>> {
        self.coordinate_maps(x, false)
            .into_iter()
            .map(|node| node.into_iter().map(|m| m.value).collect())
            .collect()
    }

    fn tau_index(&self, n: usize, i: usize) -> usize {
        self.inner.tau_index(n, i)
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

    /// d(sum_m Q_m)/dz on interval n in the interval's variables z = (u_n, u_{n+1},
    /// a_n, a_{n+1}) (d x (2d + 2M), dense over u, a_m in the columns of muscle m).
    fn interval_jacobian(&self, n: usize, u: &[Vec<f64>], s: &MuscleState) -> DMatrix<f64> {
        let (d, mm) = (self.layout.dofs, self.layout.muscles);
        let dt = self.problem.base.dt();
        let set = &self.problem.muscles;
        let mut out = DMatrix::zeros(d, 2 * d + 2 * mm);
        for m in 0..mm {
            let vars = set.variables(m);
            let k = vars.crossed.len();
            let (_, jac) = set.interval_jacobian(m, &u[n], &u[n + 1], s.a[n][m], s.a[n + 1][m], dt);
            for j in 0..d {
                for (c, &i) in vars.crossed.iter().enumerate() {
                    out[(j, i)] += jac[(j, c)];
                    out[(j, d + i)] += jac[(j, k + c)];
                }
                out[(j, 2 * d + m)] += jac[(j, 2 * k)];
                out[(j, 2 * d + mm + m)] += jac[(j, 2 * k + 1)];
            }
        }
        out
    }

    /// The Hessian of mu . sum_m Q_m on interval n in z = (u_n, u_{n+1}, a_n, a_{n+1})
    /// ((2d + 2M) square, symmetric).
    fn interval_hessian(
        &self,
        n: usize,
        u: &[Vec<f64>],
        s: &MuscleState,
        mu: &[f64],
    ) -> DMatrix<f64> {
        let (d, mm) = (self.layout.dofs, self.layout.muscles);
        let dt = self.problem.base.dt();
        let set = &self.problem.muscles;
        let mut out = DMatrix::zeros(2 * d + 2 * mm, 2 * d + 2 * mm);
        for m in 0..mm {
            let vars = set.variables(m);
            let k = vars.crossed.len();
            let h = set.interval_hessian(m, &u[n], &u[n + 1], s.a[n][m], s.a[n + 1][m], dt, mu);
            let place = |c: usize| -> usize {
                if c < k {
                    vars.crossed[c]
                } else if c < 2 * k {
                    d + vars.crossed[c - k]
                } else if c == 2 * k {
                    2 * d + m
                } else {
                    2 * d + mm + m
                }
            };
            for a in 0..2 * k + 2 {
                for b in 0..2 * k + 2 {
                    out[(place(a), place(b))] += h[(a, b)];
                }
            }
        }
        out
    }

    /// Emits (row, column, value) of the appended rows' Jacobian entries in a fixed order.
    fn emit_jacobian(&self, x: &[f64], emit: &mut dyn FnMut(usize, usize, f64)) {
        let l = &self.layout;
        let d = l.dofs;
        let dt = self.problem.base.dt();
        let maps = self.coordinate_maps(x, false);
        let u: Vec<Vec<f64>> = maps
            .iter()
            .map(|node| node.iter().map(|m| m.value).collect())
            .collect();
        let s = self.muscle_state(x);
        let set = &self.problem.muscles;
        for n in 0..l.intervals {
            // d(tau - sum Q - rho)/dx = 1 at tau, -dQ/du du/dx at the coordinates' variables.
            let jac = self.interval_jacobian(n, &u, &s);
            for j in 0..d {
                let row = l.torque_row(n, j);
                emit(row, self.tau_index(n, j), 1.0);
                let mut by_variable: BTreeMap<usize, f64> = BTreeMap::new();
                for c in 0..2 * d {
                    let map = if c < d {
                        &maps[n][c]
                    } else {
                        &maps[n + 1][c - d]
                    };
                    for &(v, g) in &map.gradient {
                        *by_variable.entry(v).or_insert(0.0) -= jac[(j, c)] * g;
                    }
                }
                for (v, value) in by_variable {
                    emit(row, v, value);
                }
                for m in 0..l.muscles {
                    if set.muscles[m].path.crosses(j) {
                        emit(row, l.activation(n, m), -jac[(j, 2 * d + m)]);
                        emit(
                            row,
                            l.activation(n + 1, m),
                            -jac[(j, 2 * d + l.muscles + m)],
                        );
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
    /// (muscle criteria, reserve penalty, torque and activation rows); entries may repeat
    /// (they are summed), i and j in any order. Every entry the structure may need is
    /// emitted whatever its value.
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
        let curved = self.inner.curved();
        let maps = self.coordinate_maps(x, curved);
        let u: Vec<Vec<f64>> = maps
            .iter()
            .map(|node| node.iter().map(|m| m.value).collect())
            .collect();
        for n in 0..l.intervals {
            let mu: Vec<f64> = (0..d).map(|j| -lambda[l.torque_row(n, j)]).collect();
            self.emit_torque_row_hessian(n, &maps, &u, &s, &mu, curved, emit);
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

    /// The Hessian of mu . sum_m Q_m on interval n in the variables, by the chain rule
    /// through the coordinate maps u(x):
    /// du/dx^T H_uu du/dx + du/dx^T H_ua (both orders) + H_aa + sum_c g_c d^2 u_c/dx^2, with
    /// H the Hessian in z = (u_n, u_{n+1}, a_n, a_{n+1}) and g_c = d(mu . Q)/du_c.
    // The interval, its coordinates and state, the multipliers, and the sink.
    #[allow(clippy::too_many_arguments)]
    fn emit_torque_row_hessian(
        &self,
        n: usize,
        maps: &[Vec<AngleMap>],
        u: &[Vec<f64>],
        s: &MuscleState,
        mu: &[f64],
        curved: bool,
        emit: &mut dyn FnMut(usize, usize, f64),
    ) {
        let l = &self.layout;
        let (d, mm) = (l.dofs, l.muscles);
        let h = self.interval_hessian(n, u, s, mu);
        let map = |c: usize| -> &AngleMap {
            if c < d {
                &maps[n][c]
            } else {
                &maps[n + 1][c - d]
            }
        };
        let activation = |a: usize| -> usize {
            if a < mm {
                l.activation(n, a)
            } else {
                l.activation(n + 1, a - mm)
            }
        };
        // The variables the coordinates of the interval depend on, and du/dx on them.
        let mut vars: Vec<usize> = (0..2 * d)
            .flat_map(|c| map(c).gradient.iter().map(|&(v, _)| v))
            .collect();
        vars.sort_unstable();
        vars.dedup();
        let pos = |v: usize| vars.binary_search(&v).expect("a listed variable");
        let mut jac = DMatrix::zeros(2 * d, vars.len());
        for c in 0..2 * d {
            for &(v, g) in &map(c).gradient {
                jac[(c, pos(v))] += g;
            }
        }
        let mut hq = jac.transpose() * h.view((0, 0), (2 * d, 2 * d)) * &jac;
        if curved {
            let dq = self.interval_jacobian(n, u, s);
            for c in 0..2 * d {
                let g: f64 = (0..d).map(|j| mu[j] * dq[(j, c)]).sum();
                for &(v, w, hv) in &map(c).hessian {
                    let (pv, pw) = (pos(v), pos(w));
                    hq[(pv.max(pw), pv.min(pw))] += g * hv;
                }
            }
        }
        for a in 0..vars.len() {
            for b in 0..=a {
                emit(vars[a], vars[b], hq[(a, b)]);
            }
        }
        let hqa = jac.transpose() * h.view((0, 2 * d), (2 * d, 2 * mm));
        for a in 0..vars.len() {
            for k in 0..2 * mm {
                emit(vars[a], activation(k), hqa[(a, k)]);
            }
        }
        for m in 0..mm {
            let (i0, i1) = (2 * d + m, 2 * d + mm + m);
            emit(activation(m), activation(m), h[(i0, i0)]);
            emit(activation(mm + m), activation(m), h[(i1, i0)]);
            emit(activation(mm + m), activation(mm + m), h[(i1, i1)]);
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
        let tau_from = self.inner.first_torque_variable();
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
            .nlp()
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
        self.inner
            .nlp()
            .constraint_bounds(&mut g_l[..b], &mut g_u[..b]);
        g_l[b..].fill(0.0);
        g_u[b..].fill(0.0);
    }

    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.start);
    }

    fn objective(&mut self, x: &[f64], new_x: bool) -> Option<f64> {
        let b = self.layout.base_variables;
        let base = self.inner.nlp_mut().objective(&x[..b], new_x)?;
        Some(base + self.muscle_objective(x))
    }

    fn objective_gradient(&mut self, x: &[f64], new_x: bool, grad: &mut [f64]) -> bool {
        let b = self.layout.base_variables;
        if !self
            .inner
            .nlp_mut()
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
        if !self
            .inner
            .nlp_mut()
            .constraints(&x[..b], new_x, &mut g[..r])
        {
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
            .nlp_mut()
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
        if !self.inner.nlp_mut().hessian_values(
            &x[..b],
            new_x,
            obj_factor,
            &lambda[..r],
            &mut values[..h],
        ) {
            return false;
        }
        values[h..].fill(0.0);
        let (index, sequence) = (&self.hessian_index, &self.hessian_sequence);
        let mut next = 0;
        let mut add = |i: usize, j: usize, v: f64| {
            let key = (i.max(j), i.min(j));
            let k = match sequence.get(next) {
                Some(&(expected, k)) if expected == key => k,
                _ => index[&key],
            };
            next += 1;
            values[k] += v;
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
            .nlp()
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
