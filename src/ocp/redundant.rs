//! The redundant transcription: the paper's eq. (4), the discrete null space method
//! without reparametrisation.
//!
//! Variables: the director coordinates q_n in R^n (n = 1..N; q_0 = F(u_0) is fixed) and the
//! torques tau_n. Constraints, in this order:
//! 1. g(q_n) = 0 at n = 1..N (m rows each);
//! 2. the DEL premultiplied by the null space matrix built from the directors,
//!    P^T(q_n) \[D2 L_d(q_{n-1}, q_n) + D1 L_d(q_n, q_{n+1})\] + dt/2 (tau_{n-1} + tau_n) = 0,
//!    n = 1..N-1, then the boundary momenta pi_0 and pi_N (the same forms as the reduced
//!    transcription with P(q) in place of DF(u));
//! 3. the target point's moving components, or a body orientation: the three rows
//!    1/2 vee(R_t^T R(q_N) - R(q_N)^T R_t) = 0 and the row tr(R_t^T R(q_N)) >= 1 (which
//!    excludes the spurious roots at pi from the target), all linear in q_N;
//! 4. the bounded revolute joint angles theta_j(q_n) in \[lower, upper\], n = 1..N, with
//!    theta = atan2(n_2^p . b_1^c, n_1^p . b_1^c) from the directors;
//! 5. when the problem sets `max_step` Delta, the per-step bound on the rotation of every
//!    rotating body, tr(R_b(q_n)^T R_b(q_{n+1})) >= 1 + 2 cos Delta, n = 0..N-1 (bilinear
//!    in q; module [`super::rotation_steps`]). There are no joint coordinates here, so the
//!    per-coordinate bounds of the reduced transcription have no counterpart.
//!
//! Path constraints are refused (use the reduced transcription).
//!
//! It serves systems whose absolute joint angles are unavailable or singular. g(q) and
//! P(q) are quadratic polynomials in q (every entry a product of two linear functions of
//! the directors), so their second derivatives are constant: they are computed once, by
//! hyper-dual numbers, and contracted with the multipliers at every Hessian evaluation.
//! Criteria that depend on the torques and on body points only (which are linear in q) are
//! evaluated on q itself: min_effort, min_torque_change, min_jerk, min_jerk_interior.
use super::criteria::Context;
use super::iterate::{momentum_term, Iterate};
use super::null_space_derivatives::NullSpaceDerivatives;
use super::problem::{OptimalControlProblem, ProblemError, Target};
use super::rotation_steps::{self, RotationStepRow};
use super::variables::{HessianSink, IndexedGradient, Var};
use crate::ipopt::{Problem, Scaling};
use crate::mechanics::constraints::orthogonal_pair;
use crate::mechanics::kinematics::body_direction;
use crate::mechanics::scalar::{constant, Real};
use crate::mechanics::{
    BodyPoint, JointKind, MultibodySystem, NodalKinematics, ReducedDynamics, ReducedTerm,
};
use nalgebra::{DMatrix, DVector, Vector3};
use num_dual::{Dual64, HyperDual64};
use std::collections::HashMap;

/// The criteria the redundant transcription evaluates (functions of tau and body points).
pub const REDUNDANT_CRITERIA: [&str; 4] = [
    "min_effort",
    "min_torque_change",
    "min_jerk",
    "min_jerk_interior",
];

/// A bounded revolute joint angle row at a node.
#[derive(Clone, Debug)]
struct AngleRow {
    node: usize,
    joint: usize,
    row: usize,
    bounds: (f64, f64),
}

/// A group of d rows given by a reduced term at a node.
#[derive(Clone, Debug)]
struct DynamicsRows {
    node: usize,
    term: ReducedTerm,
    rhs: Vec<f64>,
    first_row: usize,
}

/// The redundant DMOCC NLP of a problem.
pub struct RedundantTranscription {
    problem: OptimalControlProblem,
    dynamics: ReducedDynamics,
    nq: usize,
    d: usize,
    m: usize,
    q0: Vec<f64>,
    dynamics_rows: Vec<DynamicsRows>,
    target: Option<(BodyPoint, Vector3<f64>, Vec<usize>, usize)>,
    /// Orientation target rows (4 x n: C q_N = 0, then the trace row c . q_N >= 1) and
    /// their first row.
    orientation: Option<(DMatrix<f64>, usize)>,
    angle_rows: Vec<AngleRow>,
    rotation_rows: Vec<RotationStepRow>,
    constraint_count: usize,
    /// d^2 g_r/dq^2 for every row r of g, as (a, b, value) with a >= b.
    g_second: Vec<Vec<(usize, usize, f64)>>,
    /// dP/dq at q_0 and the constant d^2 P_ki/dq_a dq_b (a >= b), as sparse lists.
    p_derivatives: NullSpaceDerivatives,
    jacobian_structure: Vec<(usize, usize)>,
    hessian_structure: Vec<(usize, usize)>,
    hessian_index: HashMap<(usize, usize), usize>,
    start: Vec<f64>,
    scale_objective: f64,
    scale_dynamics: f64,
    scale_target: f64,
}

/// The joint angle theta of revolute joint `j` from the directors:
/// atan2(n_2^p . b_1^c, n_1^p . b_1^c) with n_1, n_2 orthogonal to the axis in the parent,
/// b_1 the same direction fixed in the child.
pub(crate) fn revolute_angle<T: Real>(system: &MultibodySystem, q: &[T], j: usize) -> T {
    let joint = &system.joints()[j];
    let JointKind::Revolute { axis } = &joint.kind else {
        return T::zero();
    };
    let (b1, b2) = orthogonal_pair(axis);
    let parent = |a: &Vector3<f64>| -> Vector3<T> {
        match joint.parent {
            None => a.map(constant::<T>),
            Some(p) => body_direction(q, p, &system.bodies()[p].director_direction(a)),
        }
    };
    let c = joint.child;
    let child_b1 = body_direction(q, c, &system.bodies()[c].director_direction(&b1));
    parent(&b2).dot(&child_b1).atan2(parent(&b1).dot(&child_b1))
}

/// The second derivatives d^2 theta_j / dq_a dq_b of revolute joint `j`'s angle at `qh`
/// (hyper-dual numbers holding q) over every pair a >= b (by position) of `coords`, handed
/// to `f(a, b, value)`; `qh` comes back with zero dual parts.
pub(crate) fn revolute_angle_hessian(
    system: &MultibodySystem,
    qh: &mut [HyperDual64],
    j: usize,
    coords: &[usize],
    f: &mut dyn FnMut(usize, usize, f64),
) {
    for (ia, &a) in coords.iter().enumerate() {
        for &b in &coords[..=ia] {
            qh[a].eps1 = 1.0;
            qh[b].eps2 = 1.0;
            let v = revolute_angle(system, qh, j).eps1eps2;
            qh[a].eps1 = 0.0;
            qh[b].eps2 = 0.0;
            f(a, b, v);
        }
    }
}

/// x_L, x_U: the torque bounds on every tau_n (`index(n, i)` its variable), no bound
/// elsewhere.
pub(crate) fn torque_variable_bounds(
    problem: &OptimalControlProblem,
    index: impl Fn(usize, usize) -> usize,
    x_l: &mut [f64],
    x_u: &mut [f64],
) {
    x_l.fill(f64::NEG_INFINITY);
    x_u.fill(f64::INFINITY);
    for k in 0..problem.intervals {
        for (i, &(lo, hi)) in problem.torque_bounds.iter().enumerate() {
            x_l[index(k, i)] = lo;
            x_u[index(k, i)] = hi;
        }
    }
}

impl RedundantTranscription {
    /// Transcribes `problem` from a reduced starting trajectory (q_n = F(u_n)).
    pub fn new(problem: OptimalControlProblem, start: &Iterate) -> Result<Self, ProblemError> {
        problem.validate()?;
        for (_, term) in &problem.criterion.terms {
            if !REDUNDANT_CRITERIA.contains(&term.name().as_str()) {
                return Err(ProblemError::Invalid(format!(
                    "the redundant transcription evaluates {REDUNDANT_CRITERIA:?}, not `{}`",
                    term.name()
                )));
            }
        }
        if !problem.path_constraints.is_empty() {
            return Err(ProblemError::Invalid(
                "the redundant transcription takes no path constraints (use the reduced one)"
                    .into(),
            ));
        }
        if !problem.custom_constraints.is_empty() {
            return Err(ProblemError::Invalid(
                "the redundant transcription takes no custom constraints (ocp::custom; use the reduced one)"
                    .into(),
            ));
        }
        if problem.system.springs().is_some() || problem.initial.free {
            return Err(ProblemError::Invalid(
                "the redundant transcription has no joint springs and a fixed u_0".into(),
            ));
        }
        let system = &problem.system;
        let (nq, d, m, n) = (
            system.coordinates(),
            system.dofs(),
            system.constraint_count(),
            problem.intervals,
        );
        let dt = problem.dt();
        let mut row = m * n;
        let mut dynamics_rows = Vec::new();
        let mut push = |node: usize, term: ReducedTerm, rhs: Vec<f64>, row: &mut usize| {
            dynamics_rows.push(DynamicsRows {
                node,
                term,
                rhs,
                first_row: *row,
            });
            *row += d;
        };
        for k in 1..n {
            push(
                k,
                ReducedTerm::discrete_euler_lagrange(dt),
                vec![0.0; d],
                &mut row,
            );
        }
        if let Some(p) = &problem.initial_momentum {
            push(0, momentum_term(0, dt), p.clone(), &mut row);
        }
        if let Some(p) = &problem.final_momentum {
            push(n, momentum_term(n, dt), p.clone(), &mut row);
        }
        // The reduced transcription of the same problem gives the moving target components
        // and the scaling factors.
        let reduced = super::transcription::Transcription::new(problem.clone(), start)?;
        let target = match &problem.target {
            Target::Point { point, position } => {
                // The components that move on the constraint manifold (a fixed one would be
                // a row dependent on g(q) = 0).
                let comps = reduced.target_components();
                let first = row;
                row += comps.len();
                Some((point.clone(), *position, comps, first))
            }
            Target::None | Target::Orientation { .. } => None,
            Target::Configuration(_) | Target::Points(_) => {
                return Err(ProblemError::Invalid(
                    "the redundant transcription takes one point target or none".into(),
                ))
            }
        };
        let orientation = match &problem.target {
            Target::Orientation { body, rotation } => {
                let first = row;
                row += 4;
                let vee = super::problem::orientation_rows(system, *body, rotation);
                let trace = super::problem::orientation_trace_row(system, *body, rotation);
                let mut rows = vee.insert_row(3, 0.0);
                rows.row_mut(3).copy_from(&trace.transpose());
                Some((rows, first))
            }
            _ => None,
        };
        let mut angle_rows = Vec::new();
        for k in 1..=n {
            for (j, joint) in system.joints().iter().enumerate() {
                let off = system.dof_offset(j);
                match joint.kind {
                    JointKind::Revolute { .. } => {
                        let b = problem.joint_bounds[off];
                        if b.0.is_finite() || b.1.is_finite() {
                            angle_rows.push(AngleRow {
                                node: k,
                                joint: j,
                                row,
                                bounds: b,
                            });
                            row += 1;
                        }
                    }
                    _ => {
                        let bounded = (off..off + joint.kind.dofs()).any(|i| {
                            problem.joint_bounds[i].0.is_finite()
                                || problem.joint_bounds[i].1.is_finite()
                        });
                        if bounded {
                            return Err(ProblemError::Invalid(format!(
                                "joint `{}`: the redundant transcription bounds revolute angles only",
                                joint.name
                            )));
                        }
                    }
                }
            }
        }
        let rotation_rows = match problem.max_step {
            Some(_) => rotation_steps::rows(system, n, row),
            None => Vec::new(),
        };
        row += rotation_rows.len();
        let q0 = system.configuration_of(&problem.initial.u);
        let (g_second, p_second) = second_derivatives(system, &q0);
        let p_derivatives = NullSpaceDerivatives::new(system, &q0, p_second);
        let mut t = RedundantTranscription {
            dynamics: ReducedDynamics::new(system),
            nq,
            d,
            m,
            q0,
            dynamics_rows,
            target,
            orientation,
            angle_rows,
            rotation_rows,
            constraint_count: row,
            g_second,
            p_derivatives,
            jacobian_structure: Vec::new(),
            hessian_structure: Vec::new(),
            hessian_index: HashMap::new(),
            start: Vec::new(),
            scale_objective: 1.0,
            scale_dynamics: 1.0,
            scale_target: 1.0,
            problem,
        };
        let mut x0 = vec![0.0; t.num_variables()];
        for k in 1..=n {
            x0[t.q_index(k, 0)..t.q_index(k, 0) + nq].copy_from_slice(start.nodes[k].q.as_slice());
        }
        for k in 0..n {
            for i in 0..d {
                x0[t.tau_index(k, i)] = start.tau[k][i];
            }
        }
        t.start = x0.clone();
        let view = t.view(&x0);
        let mut jac = Vec::new();
        t.emit_jacobian(&view, &mut |r, c, _| jac.push((r, c)));
        t.jacobian_structure = jac;
        let mut pattern = Pattern::default();
        t.add_hessian(&view, 1.0, &vec![1.0; t.constraint_count], &mut pattern);
        t.hessian_structure = pattern.entries;
        t.hessian_index = pattern.index;
        // Scaling as in the reduced transcription.
        let s = reduced.scaling_factors();
        t.scale_objective = s.objective;
        t.scale_dynamics = s.dynamics;
        t.scale_target = s.target;
        Ok(t)
    }

    fn q_index(&self, n: usize, a: usize) -> usize {
        (n - 1) * self.nq + a
    }

    fn tau_index(&self, n: usize, i: usize) -> usize {
        self.problem.intervals * self.nq + n * self.d + i
    }

    fn index(&self, var: Var) -> Option<usize> {
        match var {
            Var::U(0, _) => None,
            Var::U(n, a) => Some(self.q_index(n, a)),
            Var::Tau(n, i) => Some(self.tau_index(n, i)),
        }
    }

    /// The trajectory at x with q as its own coordinates (P = I, D^2F = 0).
    fn view(&self, x: &[f64]) -> Iterate {
        let n = self.problem.intervals;
        let mut u = vec![self.q0.clone()];
        for k in 1..=n {
            u.push(x[self.q_index(k, 0)..self.q_index(k, 0) + self.nq].to_vec());
        }
        let tau = (0..n)
            .map(|k| (0..self.d).map(|i| x[self.tau_index(k, i)]).collect())
            .collect();
        let nodes = u.iter().map(|q| NodalKinematics::identity(q)).collect();
        Iterate {
            dt: self.problem.dt(),
            u,
            tau,
            nodes,
            term_cache: Default::default(),
        }
    }

    /// q_0..q_N and tau at x, with the joint angles read back from the directors.
    pub fn joint_angles(&self, x: &[f64]) -> Vec<Vec<f64>> {
        self.view(x)
            .u
            .iter()
            .map(|q| self.problem.system.joint_angles(q))
            .collect()
    }

    /// x of a trajectory (q_n = its nodes' q, its torques).
    pub fn to_x(&self, it: &Iterate) -> Vec<f64> {
        let mut x = vec![0.0; self.problem.intervals * (self.nq + self.d)];
        for k in 1..=self.problem.intervals {
            x[self.q_index(k, 0)..self.q_index(k, 0) + self.nq]
                .copy_from_slice(it.nodes[k].q.as_slice());
        }
        for (k, t) in it.tau.iter().enumerate() {
            for (i, v) in t.iter().enumerate() {
                x[self.tau_index(k, i)] = *v;
            }
        }
        x
    }

    /// The constraint checks of a trajectory in this transcription's own rows.
    pub fn residuals(&self, it: &Iterate) -> super::checks::Residuals {
        let x = self.to_x(it);
        let mut g = vec![0.0; self.constraint_count];
        self.constraint_values(&x, &mut g);
        let amax = |r: &[f64]| r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let m = self.m * self.problem.intervals;
        let mut r = super::checks::Residuals {
            del_max: 0.0,
            initial_momentum: 0.0,
            final_momentum: 0.0,
            target: 0.0,
            bound_violation: 0.0,
            holonomic: amax(&g[..m]),
            path: 0.0,
        };
        let n = self.problem.intervals;
        for rows in &self.dynamics_rows {
            let v = amax(&g[rows.first_row..rows.first_row + self.d]);
            let is_del = rows.term == ReducedTerm::discrete_euler_lagrange(self.problem.dt());
            match (is_del, rows.node) {
                (true, _) => r.del_max = r.del_max.max(v),
                (false, 0) => r.initial_momentum = v,
                (false, k) if k == n => r.final_momentum = v,
                _ => {}
            }
        }
        let mut target = Vec::new();
        if let Some((_, first)) = &self.orientation {
            target.extend_from_slice(&g[*first..first + 3]);
            // The trace row's violation (1 - tr(R_t^T R) when below 1).
            target.push((super::problem::ORIENTATION_TRACE_LOWER - g[first + 3]).max(0.0));
        }
        if let Some((_, _, comps, first)) = &self.target {
            target.extend_from_slice(&g[*first..first + comps.len()]);
        }
        r.target = target.iter().map(|v| v * v).sum::<f64>().sqrt();
        for ar in &self.angle_rows {
            let v = g[ar.row];
            r.bound_violation = r
                .bound_violation
                .max((ar.bounds.0 - v).max(v - ar.bounds.1).max(0.0));
        }
        for t in &it.tau {
            for (v, &(lo, hi)) in t.iter().zip(&self.problem.torque_bounds) {
                r.bound_violation = r.bound_violation.max((lo - v).max(v - hi).max(0.0));
            }
        }
        r
    }

    /// The constraint values g(x) (all rows; the angle rows as angles, bounded by
    /// constraint_bounds).
    fn constraint_values(&self, x: &[f64], g: &mut [f64]) {
        let it = self.view(x);
        let system = &self.problem.system;
        let m = self.m;
        for k in 1..=self.problem.intervals {
            system.constraints(it.nodes[k].q.as_slice(), &mut g[(k - 1) * m..k * m]);
        }
        for rows in &self.dynamics_rows {
            let p = system.null_space(it.nodes[rows.node].q.as_slice());
            let mut v = p.tr_mul(&self.bracket(rows, &it));
            for &(z, b) in &rows.term.torque {
                let k = (rows.node as isize + z) as usize;
                v += DVector::from_column_slice(&it.tau[k]) * b;
            }
            for i in 0..self.d {
                g[rows.first_row + i] = v[i] - rows.rhs[i];
            }
        }
        if let Some((rows, first)) = &self.orientation {
            let v = rows * &it.nodes[self.problem.intervals].q;
            for r in 0..rows.nrows() {
                g[first + r] = v[r];
            }
        }
        if let Some((point, position, comps, first)) = &self.target {
            let x = point.position(it.nodes[self.problem.intervals].q.as_slice());
            for (r, &c) in comps.iter().enumerate() {
                g[first + r] = x[c] - position[c];
            }
        }
        for ar in &self.angle_rows {
            g[ar.row] = revolute_angle(system, it.nodes[ar.node].q.as_slice(), ar.joint);
        }
        for rr in &self.rotation_rows {
            g[rr.row] = rotation_steps::trace(
                it.nodes[rr.node].q.as_slice(),
                it.nodes[rr.node + 1].q.as_slice(),
                rr.body,
            );
        }
    }

    /// tau_0..tau_{N-1} at x.
    pub fn torques(&self, x: &[f64]) -> Vec<Vec<f64>> {
        (0..self.problem.intervals)
            .map(|k| (0..self.d).map(|i| x[self.tau_index(k, i)]).collect())
            .collect()
    }

    /// The criterion's value at x.
    pub fn criterion_value(&self, x: &[f64]) -> f64 {
        let view = self.view(x);
        self.problem.criterion.value(&self.context(), &view)
    }

    fn context(&self) -> Context<'_> {
        Context {
            system: &self.problem.system,
            dynamics: &self.dynamics,
        }
    }

    /// y = sum_z alpha_z M q_{n+z} + beta grad V of a term at node n.
    fn bracket(&self, rows: &DynamicsRows, it: &Iterate) -> DVector<f64> {
        let mut y = &self.dynamics.potential_gradient * rows.term.gravity;
        for &(z, alpha) in &rows.term.mass {
            let q = &it.nodes[(rows.node as isize + z) as usize].q;
            y += q.component_mul(&self.dynamics.mass) * alpha;
        }
        y
    }

    fn row_scale(&self, row: usize) -> f64 {
        if row < self.m * self.problem.intervals {
            return 1.0;
        }
        if self
            .dynamics_rows
            .iter()
            .any(|r| row >= r.first_row && row < r.first_row + self.d)
        {
            return self.scale_dynamics;
        }
        match &self.target {
            Some((_, _, c, first)) if row >= *first && row < first + c.len() => self.scale_target,
            _ => 1.0,
        }
    }

    /// (row, column, value) of every Jacobian entry, in a fixed order.
    fn emit_jacobian(&self, it: &Iterate, emit: &mut dyn FnMut(usize, usize, f64)) {
        let system = &self.problem.system;
        let (nq, d, m) = (self.nq, self.d, self.m);
        for k in 1..=self.problem.intervals {
            let jac = system.constraint_jacobian(it.nodes[k].q.as_slice());
            for r in 0..m {
                for a in 0..nq {
                    emit((k - 1) * m + r, self.q_index(k, a), jac[(r, a)]);
                }
            }
        }
        for rows in &self.dynamics_rows {
            let q = it.nodes[rows.node].q.as_slice();
            let p = system.null_space(q);
            let y = self.bracket(rows, it);
            // dpy(a, i) = (dP/dq_a^T y)_i.
            let mut dpy = DMatrix::zeros(nq, d);
            self.p_derivatives
                .transpose_times(q, y.as_slice(), &mut dpy);
            for &(z, alpha) in &rows.term.mass {
                let k = (rows.node as isize + z) as usize;
                if k == 0 {
                    continue;
                }
                for i in 0..d {
                    for a in 0..nq {
                        let mut v = alpha * p[(a, i)] * self.dynamics.mass[a];
                        if z == 0 {
                            v += dpy[(a, i)];
                        }
                        emit(rows.first_row + i, self.q_index(k, a), v);
                    }
                }
            }
            for &(z, b) in &rows.term.torque {
                let k = (rows.node as isize + z) as usize;
                for i in 0..d {
                    emit(rows.first_row + i, self.tau_index(k, i), b);
                }
            }
        }
        let n = self.problem.intervals;
        if let Some((rows, first)) = &self.orientation {
            for r in 0..rows.nrows() {
                for a in 0..nq {
                    emit(first + r, self.q_index(n, a), rows[(r, a)]);
                }
            }
        }
        if let Some((point, _, comps, first)) = &self.target {
            let c = point.jacobian(&it.nodes[n]);
            for (r, &comp) in comps.iter().enumerate() {
                for a in 0..nq {
                    emit(first + r, self.q_index(n, a), c[(comp, a)]);
                }
            }
        }
        for ar in &self.angle_rows {
            let q = it.nodes[ar.node].q.as_slice();
            let mut qd: Vec<Dual64> = q.iter().map(|&v| Dual64::from(v)).collect();
            for a in 0..nq {
                qd[a].eps = 1.0;
                let v = revolute_angle(system, &qd, ar.joint).eps;
                qd[a].eps = 0.0;
                emit(ar.row, self.q_index(ar.node, a), v);
            }
        }
        // Body-rotation rows: dc/dq_n = S_b q_{n+1}, dc/dq_{n+1} = S_b q_n (q_0 is fixed).
        for rr in &self.rotation_rows {
            for (node, other) in [(rr.node, rr.node + 1), (rr.node + 1, rr.node)] {
                if node == 0 {
                    continue;
                }
                for c in rotation_steps::directors(rr.body) {
                    emit(rr.row, self.q_index(node, c), it.nodes[other].q[c]);
                }
            }
        }
    }

    /// Adds sigma Hess J + sum_r lambda_r Hess c_r (unscaled) to the sink.
    fn add_hessian(&self, it: &Iterate, sigma: f64, lambda: &[f64], sink: &mut dyn ColumnSink) {
        let ctx = self.context();
        let (d, m, n) = (self.d, self.m, self.problem.intervals);
        {
            let mut adapter = VarSink {
                t: self,
                sink: &mut *sink,
                factor: 0.0,
            };
            for (w, term) in &self.problem.criterion.terms {
                adapter.factor = sigma * w;
                term.hessian(&ctx, it, &mut adapter);
            }
        }
        // g: sum_r lambda_r d^2 g_r, constant second derivatives.
        for k in 1..=n {
            for (r, entries) in self.g_second.iter().enumerate() {
                let l = lambda[(k - 1) * m + r];
                for &(a, b, v) in entries {
                    sink.add(self.q_index(k, a), self.q_index(k, b), l * v);
                }
            }
        }
        // Dynamics rows: mu . P(q_n)^T y.
        for rows in &self.dynamics_rows {
            let mu = DVector::from_column_slice(&lambda[rows.first_row..rows.first_row + d]);
            let y = self.bracket(rows, it);
            let own = rows.node;
            if own >= 1 {
                for &(a, b, k, i, v) in self.p_derivatives.second() {
                    sink.add(self.q_index(own, a), self.q_index(own, b), v * y[k] * mu[i]);
                }
            }
            // ds(a, b) = (dP/dq_a mu)_b.
            let mut ds = DMatrix::zeros(self.nq, self.nq);
            self.p_derivatives
                .times(it.nodes[own].q.as_slice(), mu.as_slice(), &mut ds);
            for &(z, alpha) in &rows.term.mass {
                let other = (own as isize + z) as usize;
                if own == 0 || other == 0 {
                    continue;
                }
                // d^2/dq_n,a dq_{n+z},b = alpha M_bb Ds_b(a). On the diagonal block (z = 0) the
                // entry (a, b) also receives alpha M_aa Ds_a(b): both ordered pairs land on
                // the same lower-triangle entry, and a = b twice.
                for a in 0..self.nq {
                    for b in 0..self.nq {
                        let ds_ab = ds[(a, b)];
                        let v = alpha * self.dynamics.mass[b] * ds_ab;
                        if z == 0 {
                            let v = if a == b { 2.0 * v } else { v };
                            sink.add(self.q_index(own, a), self.q_index(own, b), v);
                        } else {
                            sink.add(self.q_index(own, a), self.q_index(other, b), v);
                        }
                    }
                }
            }
        }
        // Target rows: linear in q, no curvature. Angle rows: hyper-dual pairs over the
        // coordinates of the parent and child bodies.
        let system = &self.problem.system;
        for ar in &self.angle_rows {
            let l = lambda[ar.row];
            let joint = &system.joints()[ar.joint];
            let mut coords: Vec<usize> = (12 * joint.child..12 * joint.child + 12).collect();
            if let Some(p) = joint.parent {
                coords.extend(12 * p..12 * p + 12);
            }
            coords.sort_unstable();
            let q = it.nodes[ar.node].q.as_slice();
            let mut qh: Vec<HyperDual64> = q.iter().map(|&v| HyperDual64::from(v)).collect();
            revolute_angle_hessian(system, &mut qh, ar.joint, &coords, &mut |a, b, v| {
                sink.add(self.q_index(ar.node, a), self.q_index(ar.node, b), l * v)
            });
        }
        // Body-rotation rows: d^2 c / dq_{n,c} dq_{n+1,c} = 1 on the body's directors.
        for rr in self.rotation_rows.iter().filter(|r| r.node >= 1) {
            for c in rotation_steps::directors(rr.body) {
                sink.add(
                    self.q_index(rr.node, c),
                    self.q_index(rr.node + 1, c),
                    lambda[rr.row],
                );
            }
        }
    }
}

/// d^2 g_r/dq^2 for every row of g and d^2 P_ki/dq_a dq_b, both constant (g and P are
/// quadratic in q), by hyper-dual numbers at q.
#[allow(clippy::type_complexity)]
fn second_derivatives(
    system: &MultibodySystem,
    q: &[f64],
) -> (
    Vec<Vec<(usize, usize, f64)>>,
    Vec<(usize, usize, usize, usize, f64)>,
) {
    let (nq, m) = (system.coordinates(), system.constraint_count());
    let mut qh: Vec<HyperDual64> = q.iter().map(|&v| HyperDual64::from(v)).collect();
    let mut gh = vec![HyperDual64::from(0.0); m];
    let mut g_second = vec![Vec::new(); m];
    let mut p_second = Vec::new();
    for a in 0..nq {
        for b in 0..=a {
            qh[a].eps1 = 1.0;
            qh[b].eps2 = 1.0;
            system.constraints(&qh, &mut gh);
            for (r, v) in gh.iter().enumerate() {
                if v.eps1eps2 != 0.0 {
                    g_second[r].push((a, b, v.eps1eps2));
                }
            }
            let p = system.null_space(&qh);
            for k in 0..nq {
                for i in 0..p.ncols() {
                    let v = p[(k, i)].eps1eps2;
                    if v != 0.0 {
                        p_second.push((a, b, k, i, v));
                    }
                }
            }
            qh[a].eps1 = 0.0;
            qh[b].eps2 = 0.0;
        }
    }
    (g_second, p_second)
}

/// Receives Hessian entries by NLP index; `add(r, c, v)` with r >= c adds to the lower
/// triangle (r < c is mirrored).
trait ColumnSink {
    fn add(&mut self, r: usize, c: usize, v: f64);
}

#[derive(Default)]
struct Pattern {
    entries: Vec<(usize, usize)>,
    index: HashMap<(usize, usize), usize>,
}

impl ColumnSink for Pattern {
    fn add(&mut self, r: usize, c: usize, _v: f64) {
        let key = (r.max(c), r.min(c));
        if !self.index.contains_key(&key) {
            self.index.insert(key, self.entries.len());
            self.entries.push(key);
        }
    }
}

struct Values<'a> {
    index: &'a HashMap<(usize, usize), usize>,
    values: &'a mut [f64],
}

impl ColumnSink for Values<'_> {
    fn add(&mut self, r: usize, c: usize, v: f64) {
        self.values[self.index[&(r.max(c), r.min(c))]] += v;
    }
}

/// A criterion's [`HessianSink`] over q and tau variables.
struct VarSink<'a, 's> {
    t: &'a RedundantTranscription,
    sink: &'s mut dyn ColumnSink,
    factor: f64,
}

impl HessianSink for VarSink<'_, '_> {
    fn add(&mut self, a: Var, b: Var, value: f64) {
        if let (Some(i), Some(j)) = (self.t.index(a), self.t.index(b)) {
            self.sink.add(i, j, self.factor * value);
        }
    }
}

impl Problem for RedundantTranscription {
    fn num_variables(&self) -> usize {
        self.problem.intervals * (self.nq + self.d)
    }

    fn num_constraints(&self) -> usize {
        self.constraint_count
    }

    fn variable_bounds(&self, x_l: &mut [f64], x_u: &mut [f64]) {
        torque_variable_bounds(&self.problem, |k, i| self.tau_index(k, i), x_l, x_u);
    }

    fn constraint_bounds(&self, g_l: &mut [f64], g_u: &mut [f64]) {
        g_l.fill(0.0);
        g_u.fill(0.0);
        for ar in &self.angle_rows {
            g_l[ar.row] = ar.bounds.0;
            g_u[ar.row] = ar.bounds.1;
        }
        if let Some(bound) = self.problem.max_step {
            for rr in &self.rotation_rows {
                g_l[rr.row] = rotation_steps::trace_lower_bound(bound);
                g_u[rr.row] = f64::INFINITY;
            }
        }
        if let Some((_, first)) = &self.orientation {
            g_l[first + 3] = super::problem::ORIENTATION_TRACE_LOWER;
            g_u[first + 3] = f64::INFINITY;
        }
    }

    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.start);
    }

    fn objective(&mut self, x: &[f64], _new_x: bool) -> Option<f64> {
        Some(self.criterion_value(x))
    }

    fn objective_gradient(&mut self, x: &[f64], _new_x: bool, grad: &mut [f64]) -> bool {
        let view = self.view(x);
        grad.fill(0.0);
        let ctx = self.context();
        for (w, term) in &self.problem.criterion.terms {
            let mut sink = IndexedGradient {
                index: |v| self.index(v),
                values: grad,
                factor: *w,
            };
            term.gradient(&ctx, &view, &mut sink);
        }
        true
    }

    fn constraints(&mut self, x: &[f64], _new_x: bool, g: &mut [f64]) -> bool {
        self.constraint_values(x, g);
        true
    }

    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.jacobian_structure.clone()
    }

    fn jacobian_values(&mut self, x: &[f64], _new_x: bool, values: &mut [f64]) -> bool {
        let it = self.view(x);
        let mut k = 0;
        self.emit_jacobian(&it, &mut |_, _, v| {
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
        _new_x: bool,
        sigma: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> bool {
        let it = self.view(x);
        values.fill(0.0);
        let mut sink = Values {
            index: &self.hessian_index,
            values,
        };
        self.add_hessian(&it, sigma, lambda, &mut sink);
        true
    }

    fn scaling(&self) -> Option<Scaling> {
        Some(Scaling {
            objective: self.scale_objective,
            variables: None,
            constraints: Some(
                (0..self.constraint_count)
                    .map(|r| self.row_scale(r))
                    .collect(),
            ),
        })
    }
}

/// A revolute joint angle theta_j(q_n) read back from the directors, as a function of the
/// NLP variables: its value, its gradient and (on request) its Hessian's lower triangle
/// (a >= b, each pair once), by dual and hyper-dual numbers through
/// theta = atan2(n_2^p . b_1^c, n_1^p . b_1^c).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AngleMap {
    /// theta_j(q_n) \[rad\].
    pub value: f64,
    /// (variable, d theta / d x_variable).
    pub gradient: Vec<(usize, f64)>,
    /// (a, b, d^2 theta / dx_a dx_b) with a >= b.
    pub hessian: Vec<(usize, usize, f64)>,
}

impl RedundantTranscription {
    /// The problem.
    pub fn problem(&self) -> &OptimalControlProblem {
        &self.problem
    }

    /// The NLP index of tau_{n,i}.
    pub fn torque_variable(&self, n: usize, i: usize) -> usize {
        self.tau_index(n, i)
    }

    /// The first torque variable (all variables before it are director coordinates).
    pub fn first_torque_variable(&self) -> usize {
        self.problem.intervals * self.nq
    }

    /// The reference torque of the scaling (that of the reduced transcription of the same
    /// problem from the same start) \[N m\].
    pub fn reference_torque(&self) -> f64 {
        1.0 / (self.problem.dt() * self.scale_dynamics)
    }

    /// The unscaled constraint values g(x), all rows.
    pub fn constraint_rows(&self, x: &[f64]) -> Vec<f64> {
        let mut g = vec![0.0; self.constraint_count];
        self.constraint_values(x, &mut g);
        g
    }

    /// The equality row groups (first row, count, kind): `holonomic` (g(q_n) = 0), `del`,
    /// `initial_momentum`, `final_momentum`, `target` (the angle rows are bounds and are not
    /// listed).
    pub fn row_groups(&self) -> Vec<(usize, usize, &'static str)> {
        let n = self.problem.intervals;
        let mut out = vec![(0, self.m * n, "holonomic")];
        for rows in &self.dynamics_rows {
            let kind = if rows.term == ReducedTerm::discrete_euler_lagrange(self.problem.dt()) {
                "del"
            } else if rows.node == 0 {
                "initial_momentum"
            } else {
                "final_momentum"
            };
            out.push((rows.first_row, self.d, kind));
        }
        if let Some((_, first)) = &self.orientation {
            out.push((*first, 3, "target"));
        }
        if let Some((_, _, comps, first)) = &self.target {
            out.push((*first, comps.len(), "target"));
        }
        out
    }

    /// The revolute joint angles theta_j(q_n) at node n as functions of the variables (one
    /// per joint; at n = 0, q_0 is fixed and the gradients are empty). Every entry of the
    /// coordinates of the joint's parent and child bodies is listed, zero or not, so that
    /// the sparsity does not depend on x. Joints that are not revolute give an empty map
    /// (value 0).
    pub fn joint_angle_maps(&self, x: &[f64], node: usize, second: bool) -> Vec<AngleMap> {
        let system = &self.problem.system;
        let q: Vec<f64> = if node == 0 {
            self.q0.clone()
        } else {
            x[self.q_index(node, 0)..self.q_index(node, 0) + self.nq].to_vec()
        };
        (0..system.joints().len())
            .map(|j| {
                let joint = &system.joints()[j];
                if !matches!(joint.kind, JointKind::Revolute { .. }) {
                    return AngleMap::default();
                }
                let value = revolute_angle(system, &q, j);
                if node == 0 {
                    return AngleMap {
                        value,
                        ..AngleMap::default()
                    };
                }
                let mut coords: Vec<usize> = (12 * joint.child..12 * joint.child + 12).collect();
                if let Some(p) = joint.parent {
                    coords.extend(12 * p..12 * p + 12);
                }
                coords.sort_unstable();
                let mut qd: Vec<Dual64> = q.iter().map(|&v| Dual64::from(v)).collect();
                let mut gradient = Vec::with_capacity(coords.len());
                for &a in &coords {
                    qd[a].eps = 1.0;
                    gradient.push((self.q_index(node, a), revolute_angle(system, &qd, j).eps));
                    qd[a].eps = 0.0;
                }
                let mut hessian = Vec::new();
                if second {
                    let mut qh: Vec<HyperDual64> =
                        q.iter().map(|&v| HyperDual64::from(v)).collect();
                    for (ia, &a) in coords.iter().enumerate() {
                        for &b in &coords[..=ia] {
                            qh[a].eps1 = 1.0;
                            qh[b].eps2 = 1.0;
                            let v = revolute_angle(system, &qh, j).eps1eps2;
                            qh[a].eps1 = 0.0;
                            qh[b].eps2 = 0.0;
                            hessian.push((self.q_index(node, a), self.q_index(node, b), v));
                        }
                    }
                }
                AngleMap {
                    value,
                    gradient,
                    hessian,
                }
            })
            .collect()
    }
}
