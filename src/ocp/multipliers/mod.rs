//! The multiplier transcription: the forced DEL in director coordinates with the
//! constraint forces kept, linear in the number of bodies.
//!
//! Variables: the director coordinates q_n (n = 1..N; q_0 = F(u_0) is fixed), the torques
//! tau_n (n = 0..N-1) and, for every node with a dynamics row, the multipliers lambda_n of
//! the holonomic constraints. Constraints, in this order:
//! 1. g(q_n) = 0, n = 1..N (m rows each);
//! 2. in the nq director coordinates, the DEL at n = 1..N-1,
//!    `-M (q_{n+1} - 2 q_n + q_{n-1})/dt - dt grad V + G(q_n)^T lambda_n
//!    + B(q_n)^T dt/2 (tau_{n-1} + tau_n) = 0`,
//!    then the boundary momenta, `M (q_1 - q_0)/dt + dt/2 grad V + G(q_0)^T lambda_0
//!    + B(q_0)^T (-dt/2 tau_0 - pi_0) = 0` and `M (q_N - q_{N-1})/dt - dt/2 grad V
//!    + G(q_N)^T lambda_N + B(q_N)^T (dt/2 tau_{N-1} - pi_N) = 0`;
//! 3. the target points' moving components, linear in q_N;
//! 4. the bounded revolute joint angles theta_j(q_n) in \[lower, upper\], n = 1..N, read
//!    from the directors as in the redundant transcription.
//!
//! Premultiplied by P(q_n)^T, which annihilates G(q_n)^T and inverts B(q_n)^T
//! ([`joint_torques`]), row group 2 is the redundant transcription's DEL, and with
//! q_n = F(u_n) the reduced one: the three transcriptions have the same solutions (u, tau).
//! But here every row touches one body and its joints: M is constant and diagonal, g and
//! G are constant quadratic and linear forms ([`constraint_forms`]), B^T tau is a couple on
//! a joint's two bodies. The Jacobian and the Hessian have O(bodies x N) non-zeros where the
//! null space transcriptions have O(sum of root-path lengths x N): quadratic in the length
//! of a chain.
//!
//! It serves revolute, universal and fixed joints, gravity (no joint springs or dampers),
//! a fixed u_0, point targets and the criteria of the torques alone (min_effort,
//! min_torque_change); other problems are refused with the reason.
mod assembly;
pub mod constraint_forms;
pub mod joint_torques;
mod rows;
mod scaling;

use super::criteria::Context;
use super::iterate::{momentum_term, Iterate};
use super::problem::{OptimalControlProblem, ProblemError, Target};
use super::variables::{HessianSink, IndexedGradient, Var};
use crate::ipopt::{Problem, Scaling};
use crate::mechanics::{BodyPoint, JointKind, ReducedDynamics, ReducedTerm};
use assembly::Assembly;
use constraint_forms::ConstraintForms;
use joint_torques::JointTorques;

pub use scaling::multiplier_scaling;

/// The criteria the multiplier transcription evaluates (functions of tau alone).
pub const MULTIPLIER_CRITERIA: [&str; 2] = ["min_effort", "min_torque_change"];

/// A dynamics row group: nq rows at a node, with the node's multipliers.
#[derive(Clone, Debug)]
struct DynamicsRows {
    node: usize,
    term: ReducedTerm,
    /// pi (d values): the momentum the row prescribes (zeros for the DEL).
    rhs: Vec<f64>,
    first_row: usize,
    /// Index of the first of the group's m multipliers in x.
    first_lambda: usize,
}

/// The moving components of a target point.
#[derive(Clone, Debug)]
struct TargetRows {
    point: BodyPoint,
    position: nalgebra::Vector3<f64>,
    components: Vec<usize>,
    first_row: usize,
}

/// A row of revolute joint angles read from the directors: sum of sign theta_j(q_node)
/// (a bound at one node, or a step between two).
#[derive(Clone, Debug)]
struct AngleRow {
    joint: usize,
    row: usize,
    bounds: (f64, f64),
    /// (node, sign).
    terms: Vec<(usize, f64)>,
}

/// The multiplier DMOCC NLP of a problem.
pub struct MultiplierTranscription {
    problem: OptimalControlProblem,
    dynamics: ReducedDynamics,
    forms: ConstraintForms,
    torques: JointTorques,
    nq: usize,
    d: usize,
    m: usize,
    q0: Vec<f64>,
    dynamics_rows: Vec<DynamicsRows>,
    targets: Vec<TargetRows>,
    angle_rows: Vec<AngleRow>,
    rotation_rows: Vec<super::rotation_steps::RotationStepRow>,
    variable_count: usize,
    constraint_count: usize,
    scales: super::transcription::ScalingFactors,
    start: Vec<f64>,
    jacobian: Assembly,
    hessian: Assembly,
}

/// Why the multiplier transcription cannot take `problem`, if it cannot.
pub fn refusal(problem: &OptimalControlProblem) -> Option<String> {
    let why = |s: &str| Some(format!("the multiplier transcription {s}"));
    for (_, term) in &problem.criterion.terms {
        if !MULTIPLIER_CRITERIA.contains(&term.name().as_str()) {
            return why(&format!(
                "evaluates {MULTIPLIER_CRITERIA:?}, not `{}`",
                term.name()
            ));
        }
    }
    for (j, joint) in problem.system.joints().iter().enumerate() {
        let off = problem.system.dof_offset(j);
        let bounds = &problem.joint_bounds[off..off + joint.kind.dofs()];
        match joint.kind {
            JointKind::Revolute { .. } => {
                let (lo, hi) = bounds[0];
                let inside = lo > -std::f64::consts::PI && hi < std::f64::consts::PI;
                let bounded = lo.is_finite() || hi.is_finite();
                if (bounded || problem.max_step.is_some()) && !inside {
                    return why(&format!(
                        "reads joint angles back from the directors in (-180, 180] deg (for bounds and per-step bounds): joint `{}` has bounds [{}, {}] deg; give bounds inside (-180, 180), or set [time] max_step_deg = \"off\" for an unbounded joint",
                        joint.name,
                        lo.to_degrees(),
                        hi.to_degrees()
                    ));
                }
            }
            JointKind::Universal { .. } => {
                if problem.max_step.is_some()
                    || bounds.iter().any(|b| b.0.is_finite() || b.1.is_finite())
                {
                    return why(&format!(
                        "bounds revolute angles only (joint bounds and per-step bounds): joint `{}` is universal; remove its bounds and set [time] max_step_deg = \"off\", or use the reduced one",
                        joint.name
                    ));
                }
            }
            JointKind::Fixed => {}
            JointKind::Spherical | JointKind::Free => {
                return why(&format!(
                    "takes revolute, universal and fixed joints: joint `{}` is not one",
                    joint.name
                ))
            }
        }
    }
    if !problem.path_constraints.is_empty() || !problem.custom_constraints.is_empty() {
        return why("takes no path or custom constraints (use the reduced one)");
    }
    if problem.system.springs().is_some() {
        return why("has no joint springs or dampers (use the reduced one)");
    }
    if problem.initial.free {
        return why("needs a fixed u_0 (use the reduced one)");
    }
    if matches!(
        problem.target,
        Target::Configuration(_) | Target::Orientation { .. }
    ) {
        return why("takes point targets or none (use the reduced one)");
    }
    None
}

impl MultiplierTranscription {
    /// Transcribes `problem` from a reduced starting trajectory (q_n = F(u_n), zero
    /// multipliers).
    pub fn new(problem: OptimalControlProblem, start: &Iterate) -> Result<Self, ProblemError> {
        problem.validate()?;
        if let Some(why) = refusal(&problem) {
            return Err(ProblemError::Invalid(why));
        }
        let system = &problem.system;
        let torques = JointTorques::new(system).map_err(|j| {
            ProblemError::Invalid(format!("the multiplier transcription: joint `{j}`"))
        })?;
        let (nq, d, m, n) = (
            system.coordinates(),
            system.dofs(),
            system.constraint_count(),
            problem.intervals,
        );
        let dt = problem.dt();
        let mut row = m * n;
        let mut var = n * (nq + d);
        let mut dynamics_rows = Vec::new();
        let mut push = |node: usize, term: ReducedTerm, rhs: Vec<f64>| {
            dynamics_rows.push(DynamicsRows {
                node,
                term,
                rhs,
                first_row: row,
                first_lambda: var,
            });
            row += nq;
            var += m;
        };
        for k in 1..n {
            push(k, ReducedTerm::discrete_euler_lagrange(dt), vec![0.0; d]);
        }
        if let Some(p) = &problem.initial_momentum {
            push(0, momentum_term(0, dt), p.clone());
        }
        if let Some(p) = &problem.final_momentum {
            push(n, momentum_term(n, dt), p.clone());
        }
        let mut targets = Vec::new();
        for (point, position) in problem.target.points() {
            let components = super::transcription::moving_components(&problem, point, position)?;
            targets.push(TargetRows {
                point: point.clone(),
                position: *position,
                first_row: row,
                components: components.clone(),
            });
            row += components.len();
        }
        let mut angle_rows = Vec::new();
        for k in 1..=n {
            for (j, joint) in system.joints().iter().enumerate() {
                if let JointKind::Revolute { .. } = joint.kind {
                    let b = problem.joint_bounds[system.dof_offset(j)];
                    if b.0.is_finite() || b.1.is_finite() {
                        angle_rows.push(AngleRow::bound(k, j, row, b));
                        row += 1;
                    }
                }
            }
        }
        // The per-step bounds: every revolute angle's step, as the reduced transcription's
        // |u_{n+1} - u_n| <= Delta, and every rotating body's rotation per step.
        let mut rotation_rows = Vec::new();
        if let Some(delta) = problem.max_step {
            for k in 0..n {
                for (j, joint) in system.joints().iter().enumerate() {
                    if let JointKind::Revolute { .. } = joint.kind {
                        angle_rows.push(AngleRow::step(k, j, row, delta));
                        row += 1;
                    }
                }
            }
            rotation_rows = super::rotation_steps::rows(system, n, row);
            row += rotation_rows.len();
        }
        let dynamics = ReducedDynamics::new(system);
        let scales = multiplier_scaling(&problem, &dynamics, start);
        let q0 = system.configuration_of(&problem.initial.u);
        let mut t = MultiplierTranscription {
            forms: ConstraintForms::new(system),
            torques,
            nq,
            d,
            m,
            q0,
            dynamics_rows,
            targets,
            angle_rows,
            rotation_rows,
            variable_count: var,
            constraint_count: row,
            scales,
            start: Vec::new(),
            jacobian: Assembly::default(),
            hessian: Assembly::default(),
            dynamics,
            problem,
        };
        t.start = t.to_x(start);
        let x0 = t.start.clone();
        t.jacobian = Assembly::record(false, |emit| t.emit_jacobian(&x0, emit));
        let ones = vec![1.0; t.constraint_count];
        t.hessian = Assembly::record(true, |emit| t.emit_hessian(&x0, 1.0, &ones, emit));
        Ok(t)
    }

    fn q_index(&self, n: usize, a: usize) -> usize {
        (n - 1) * self.nq + a
    }

    fn tau_index(&self, n: usize, i: usize) -> usize {
        self.problem.intervals * self.nq + n * self.d + i
    }

    /// q_n at x (q_0 is fixed).
    fn q<'a>(&'a self, x: &'a [f64], n: usize) -> &'a [f64] {
        if n == 0 {
            &self.q0
        } else {
            &x[self.q_index(n, 0)..self.q_index(n, 0) + self.nq]
        }
    }

    /// tau_n at x.
    fn tau<'a>(&self, x: &'a [f64], n: usize) -> &'a [f64] {
        &x[self.tau_index(n, 0)..self.tau_index(n, 0) + self.d]
    }

    /// x of a reduced trajectory: q_n = F(u_n), its torques, zero multipliers.
    pub fn to_x(&self, it: &Iterate) -> Vec<f64> {
        let mut x = vec![0.0; self.variable_count];
        for k in 1..=self.problem.intervals {
            let q = self.problem.system.configuration_of(&it.u[k]);
            let i = self.q_index(k, 0);
            x[i..i + self.nq].copy_from_slice(&q);
        }
        for (k, t) in it.tau.iter().enumerate() {
            let i = self.tau_index(k, 0);
            x[i..i + self.d].copy_from_slice(t);
        }
        x
    }

    /// The joint angles u_0..u_N at x, read back from the directors (u_0 as given).
    pub fn joint_angles(&self, x: &[f64]) -> Vec<Vec<f64>> {
        let mut u = vec![self.problem.initial.u.clone()];
        for k in 1..=self.problem.intervals {
            u.push(self.problem.system.joint_angles(self.q(x, k)));
        }
        u
    }

    /// tau_0..tau_{N-1} at x.
    pub fn torques(&self, x: &[f64]) -> Vec<Vec<f64>> {
        (0..self.problem.intervals)
            .map(|k| self.tau(x, k).to_vec())
            .collect()
    }

    /// The trajectory at x as the reduced transcription reads it.
    pub fn iterate(&self, x: &[f64]) -> Iterate {
        Iterate::new(&self.problem, self.joint_angles(x), self.torques(x))
    }

    /// The problem transcribed.
    pub fn problem(&self) -> &OptimalControlProblem {
        &self.problem
    }

    /// The scales (those of the reduced transcription of the same start).
    pub fn scaling_factors(&self) -> &super::transcription::ScalingFactors {
        &self.scales
    }

    /// The torques-only trajectory the criteria read.
    fn controls(&self, x: &[f64]) -> Iterate {
        Iterate::of_torques(self.problem.dt(), self.torques(x))
    }

    fn context(&self) -> Context<'_> {
        Context {
            system: &self.problem.system,
            dynamics: &self.dynamics,
        }
    }

    /// The NLP index of a criterion variable (the criteria read torques only).
    fn index(&self, var: Var) -> Option<usize> {
        match var {
            Var::Tau(n, i) => Some(self.tau_index(n, i)),
            Var::U(..) => None,
        }
    }

    /// The variable factors 1/unit: 1/L on positions, 1 on directors, 1/tau_ref on torques,
    /// dt tau_ref (or dt tau_ref / L on the point-coincidence rows) as the unit of a
    /// multiplier.
    pub fn variable_scaling(&self) -> Vec<f64> {
        let (l, tau, dt) = (
            self.scales.reference_length,
            self.scales.reference_torque,
            self.problem.dt(),
        );
        let mut s = vec![1.0; self.variable_count];
        for k in 1..=self.problem.intervals {
            for a in 0..self.nq {
                if a % 12 < 3 {
                    s[self.q_index(k, a)] = 1.0 / l;
                }
            }
        }
        for k in 0..self.problem.intervals {
            for i in 0..self.d {
                s[self.tau_index(k, i)] = 1.0 / tau;
            }
        }
        let gap = self.gap_rows();
        for rows in &self.dynamics_rows {
            for r in 0..self.m {
                let unit = if gap[r] { dt * tau / l } else { dt * tau };
                s[rows.first_lambda + r] = 1.0 / unit;
            }
        }
        s
    }

    /// Whether each row of g is a point-coincidence (length) row of a joint.
    fn gap_rows(&self) -> Vec<bool> {
        let system = &self.problem.system;
        let mut gap = vec![false; 6 * system.bodies().len()];
        for joint in system.joints() {
            if matches!(joint.kind, JointKind::Free) {
                continue;
            }
            let k = joint.kind.constraints();
            gap.extend((0..k).map(|i| i < 3));
        }
        gap
    }

    /// The factor of every constraint row.
    fn row_scales(&self) -> Vec<f64> {
        let l = self.scales.reference_length;
        let mut s = vec![1.0; self.constraint_count];
        let gap = self.gap_rows();
        for k in 0..self.problem.intervals {
            for (r, &is_gap) in gap.iter().enumerate() {
                if is_gap {
                    s[k * self.m + r] = 1.0 / l;
                }
            }
        }
        for rows in &self.dynamics_rows {
            for a in 0..self.nq {
                let position = a % 12 < 3;
                s[rows.first_row + a] = self.scales.dynamics * if position { l } else { 1.0 };
            }
        }
        for t in &self.targets {
            for r in 0..t.components.len() {
                s[t.first_row + r] = self.scales.target;
            }
        }
        s
    }
}

/// A criterion's [`HessianSink`] into the emission of [`MultiplierTranscription`].
struct CriterionHessian<'a, 'e> {
    t: &'a MultiplierTranscription,
    emit: &'e mut dyn FnMut(usize, usize, f64),
    factor: f64,
}

impl HessianSink for CriterionHessian<'_, '_> {
    fn add(&mut self, a: Var, b: Var, value: f64) {
        if let (Some(i), Some(j)) = (self.t.index(a), self.t.index(b)) {
            (self.emit)(i.max(j), i.min(j), self.factor * value);
        }
    }
}

impl Problem for MultiplierTranscription {
    fn num_variables(&self) -> usize {
        self.variable_count
    }

    fn num_constraints(&self) -> usize {
        self.constraint_count
    }

    fn variable_bounds(&self, x_l: &mut [f64], x_u: &mut [f64]) {
        super::redundant::torque_variable_bounds(
            &self.problem,
            |k, i| self.tau_index(k, i),
            x_l,
            x_u,
        );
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
                g_l[rr.row] = super::rotation_steps::trace_lower_bound(bound);
                g_u[rr.row] = f64::INFINITY;
            }
        }
    }

    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.start);
    }

    fn objective(&mut self, x: &[f64], _new_x: bool) -> Option<f64> {
        let v = self
            .problem
            .criterion
            .value(&self.context(), &self.controls(x));
        v.is_finite().then_some(v)
    }

    fn objective_gradient(&mut self, x: &[f64], _new_x: bool, grad: &mut [f64]) -> bool {
        let it = self.controls(x);
        grad.fill(0.0);
        let ctx = self.context();
        for (w, term) in &self.problem.criterion.terms {
            let mut sink = IndexedGradient {
                index: |v| self.index(v),
                values: grad,
                factor: *w,
            };
            term.gradient(&ctx, &it, &mut sink);
        }
        grad.iter().all(|v| v.is_finite())
    }

    fn constraints(&mut self, x: &[f64], _new_x: bool, g: &mut [f64]) -> bool {
        self.constraint_values(x, g);
        g.iter().all(|v| v.is_finite())
    }

    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.jacobian.structure().to_vec()
    }

    fn jacobian_values(&mut self, x: &[f64], _new_x: bool, values: &mut [f64]) -> bool {
        self.jacobian
            .fill(values, |emit| self.emit_jacobian(x, emit))
            && values.iter().all(|v| v.is_finite())
    }

    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hessian.structure().to_vec()
    }

    fn hessian_values(
        &mut self,
        x: &[f64],
        _new_x: bool,
        sigma: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> bool {
        self.hessian
            .fill(values, |emit| self.emit_hessian(x, sigma, lambda, emit))
            && values.iter().all(|v| v.is_finite())
    }

    fn scaling(&self) -> Option<Scaling> {
        Some(Scaling {
            objective: self.scales.objective,
            variables: None,
            constraints: Some(self.row_scales()),
        })
    }
}
