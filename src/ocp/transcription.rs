//! The DMOCC transcription: an [`OptimalControlProblem`] as a sparse Ipopt NLP.
//!
//! Variables: u_n (n = 1..N, and u_0 when free) and tau_n (n = 0..N-1).
//! Constraints, in this order:
//! 1. the reduced DEL at n = 1..N-1 (d rows each);
//! 2. the left momentum at t_0, pi_0 = given (d rows), when given;
//! 3. the right momentum at t_N, pi_N = given (d rows), when given;
//! 4. the final condition: body points x(u_N) = targets (the components that depend on
//!    u; a structurally zero component is checked once and never handed to Ipopt), a body
//!    orientation (three rows linear in q_N, then the inequality tr(R_t^T R(q_N)) >= 1
//!    that excludes the rotations by pi from the target), or u_N = given;
//! 5. the workspace constraints lower <= a . x(u_n) <= upper at n = 1..N, and at n = 0
//!    when u_0 is free (a fixed u_0 is checked by [`OptimalControlProblem::validate`]);
//! 6. the per-step bounds -Delta <= u_{n+1,i} - u_{n,i} <= Delta on every rotational joint
//!    coordinate i, n = 0..N-1 (linear inequalities; when the problem sets `max_step`);
//! 7. the per-step bounds on the rotation of every rotating body b,
//!    tr(R_b(q_n)^T R_b(q_{n+1})) >= 1 + 2 cos Delta (module [`super::rotation_steps`]).
//! 8. the user-defined constraints lower <= g(values at node n) <= upper
//!    ([`super::custom`], derivatives by automatic differentiation; each row scaled by its
//!    own sensitivity at the start).
//!
//! Joint-angle and torque bounds are variable bounds. The constraint Jacobian and the
//! Hessian of the Lagrangian are exact and banded: each node couples to its neighbours
//! only (to three on either side for the jerk criteria), so their cost grows linearly in N.
use super::criteria::{Context, TermCoupling};
use super::iterate::{momentum_term, Iterate};
use super::problem::{OptimalControlProblem, ProblemError, Target};
use super::rotation_steps::{self, RotationStepRow};
use super::variables::{
    add_u_block, DenseGradient, HessianPattern, HessianSequence, HessianSink, Layout, Var,
};
use crate::ipopt::{Problem, Scaling};
use crate::mechanics::{BodyPoint, CoordinateCoupling, ReducedDynamics, ReducedTerm};
use nalgebra::{DMatrix, DVector, Vector3};
use std::collections::HashMap;

/// A group of d constraint rows given by a reduced term at a node.
#[derive(Clone, Debug)]
struct DynamicsRows {
    node: usize,
    term: ReducedTerm,
    rhs: Vec<f64>,
    first_row: usize,
}

/// One path-constraint row: lower <= a . x(u_n) <= upper.
#[derive(Clone, Debug)]
struct PathRow {
    constraint: usize,
    node: usize,
    row: usize,
}

/// One per-step bound row: -Delta <= u_{node+1,dof} - u_{node,dof} <= Delta.
#[derive(Clone, Debug)]
struct StepRow {
    node: usize,
    dof: usize,
    row: usize,
}

/// One body point's target rows.
#[derive(Clone, Debug)]
struct PointRows {
    point: BodyPoint,
    position: Vector3<f64>,
    components: Vec<usize>,
    first_row: usize,
}

/// The final condition's rows.
#[derive(Clone, Debug)]
enum FinalRows {
    None,
    /// Body points at target positions: the rows of each point's moving components, one
    /// point after the other from `first_row`.
    Points {
        targets: Vec<PointRows>,
        first_row: usize,
    },
    Configuration {
        u: Vec<f64>,
        first_row: usize,
    },
    /// Rows C q_N = 0 (a body orientation), then the row c . q_N >= 1 (its trace) at
    /// `first_row + rows.nrows()`.
    Linear {
        rows: DMatrix<f64>,
        trace: DVector<f64>,
        first_row: usize,
    },
}

/// How the NLP is scaled (spec section 3a), from the problem itself: every factor is a
/// physical magnitude of the problem, so the same physical problem in other units (or
/// heavier, larger, without gravity) is the same scaled NLP.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalingFactors {
    /// Objective factor 1 / max(|J(x_0)|, max_i |dJ/dx_i(x_0)| s_i), with s_i the natural
    /// unit of variable i (1 rad, L, tau_ref, tau_ref / L).
    pub objective: f64,
    /// Factor of the DEL and momentum rows of rotational coordinates, 1/(dt tau_ref); the
    /// rows of translational coordinates get L/(dt tau_ref).
    pub dynamics: f64,
    /// Factor of the target and workspace rows, 1 / max(|target|, L/1000) (per metre).
    pub target: f64,
    /// tau_ref \[N m\]: the largest joint torque that the starting trajectory needs (its
    /// inverse dynamics: gravity and inertia along the start), at least the inertial torque
    /// lambda_max(P^T M P(u_0)) (1 rad) / T^2.
    pub reference_torque: f64,
    /// L \[m\]: the system's size, the largest distance of a centre of mass from the origin
    /// at u_0 or the largest radius of gyration.
    pub reference_length: f64,
}

/// The DMOCC NLP of a problem, from a starting trajectory.
pub struct Transcription {
    problem: OptimalControlProblem,
    dynamics: ReducedDynamics,
    layout: Layout,
    dynamics_rows: Vec<DynamicsRows>,
    final_rows: FinalRows,
    path_rows: Vec<PathRow>,
    step_rows: Vec<StepRow>,
    rotation_rows: Vec<RotationStepRow>,
    /// The joint coordinates each body's orientation depends on.
    body_dofs: Vec<Vec<usize>>,
    /// Which pairs of joint coordinates the tree couples: the dynamics' Jacobian and
    /// Hessian blocks, and the Hessians of the built-in terms, are handed to Ipopt on
    /// those pairs only.
    coupling: CoordinateCoupling,
    custom_rows: Vec<super::custom::CustomRows>,
    /// Factor of each custom row (from the first custom row on), see
    /// [`Transcription::custom_row_scales`].
    custom_scales: Vec<f64>,
    rotational: Vec<bool>,
    constraint_count: usize,
    jacobian_structure: Vec<(usize, usize)>,
    hessian_structure: Vec<(usize, usize)>,
    hessian_index: HashMap<(usize, usize), usize>,
    hessian_sequence: Vec<((usize, usize), usize)>,
    start: Vec<f64>,
    scaling: ScalingFactors,
    use_scaling: bool,
    cache: Option<(Vec<f64>, Iterate)>,
    last_good: Option<Vec<f64>>,
}

impl Transcription {
    /// Transcribes `problem`, starting from the trajectory `start` (u_0..u_N, tau_0..tau_{N-1}).
    pub fn new(problem: OptimalControlProblem, start: &Iterate) -> Result<Self, ProblemError> {
        problem.validate()?;
        let d = problem.dofs();
        let n = problem.intervals;
        if start.u.len() != n + 1 || start.tau.len() != n {
            return Err(ProblemError::Invalid(format!(
                "the starting trajectory has {} nodes and {} intervals, the problem {} and {n}",
                start.u.len(),
                start.tau.len(),
                n + 1
            )));
        }
        let dt = problem.dt();
        let dynamics = ReducedDynamics::new(&problem.system);
        let layout = Layout {
            dofs: d,
            intervals: n,
            initial_free: problem.initial.free,
        };
        let mut rows = Vec::new();
        let mut row = 0;
        for k in 1..n {
            rows.push(DynamicsRows {
                node: k,
                term: ReducedTerm::discrete_euler_lagrange(dt),
                rhs: vec![0.0; d],
                first_row: row,
            });
            row += d;
        }
        if let Some(p) = &problem.initial_momentum {
            rows.push(DynamicsRows {
                node: 0,
                term: momentum_term(0, dt),
                rhs: p.clone(),
                first_row: row,
            });
            row += d;
        }
        if let Some(p) = &problem.final_momentum {
            rows.push(DynamicsRows {
                node: n,
                term: momentum_term(n, dt),
                rhs: p.clone(),
                first_row: row,
            });
            row += d;
        }
        let final_rows = match &problem.target {
            Target::None => FinalRows::None,
            Target::Configuration(u) => {
                let f = FinalRows::Configuration {
                    u: u.clone(),
                    first_row: row,
                };
                row += d;
                f
            }
            Target::Orientation { body, rotation } => {
                let f = FinalRows::Linear {
                    rows: super::problem::orientation_rows(&problem.system, *body, rotation),
                    trace: super::problem::orientation_trace_row(&problem.system, *body, rotation),
                    first_row: row,
                };
                row += 4;
                f
            }
            Target::Point { .. } | Target::Points(_) => {
                let first_row = row;
                let mut targets = Vec::new();
                for (point, position) in problem.target.points() {
                    let components = moving_components(&problem, point, position)?;
                    targets.push(PointRows {
                        point: point.clone(),
                        position: *position,
                        first_row: row,
                        components: components.clone(),
                    });
                    row += components.len();
                }
                FinalRows::Points { targets, first_row }
            }
        };
        // Workspace constraints at n = 1..N; a direction along which the point never moves
        // is checked once and not handed to Ipopt.
        let mut path_rows = Vec::new();
        for (c, pc) in problem.path_constraints.iter().enumerate() {
            let (moving, v) = moving_direction(&problem, &pc.point, &pc.direction);
            if !moving {
                if v < pc.lower || v > pc.upper {
                    return Err(ProblemError::Invalid(format!(
                        "path constraint {c}: a . x = {v} for every configuration, outside [{}, {}]",
                        pc.lower, pc.upper
                    )));
                }
                continue;
            }
            for node in usize::from(!problem.initial.free)..=n {
                path_rows.push(PathRow {
                    constraint: c,
                    node,
                    row,
                });
                row += 1;
            }
        }
        let mut step_rows = Vec::new();
        if problem.max_step.is_some() {
            let rotational = super::quality::rotational_dofs(&problem.system);
            for node in 0..n {
                for (dof, _) in rotational.iter().enumerate().filter(|(_, r)| **r) {
                    step_rows.push(StepRow { node, dof, row });
                    row += 1;
                }
            }
        }
        let mut rotation_rows = Vec::new();
        if problem.max_step.is_some() {
            rotation_rows = rotation_steps::rows(&problem.system, n, row);
            row += rotation_rows.len();
        }
        let body_dofs = (0..problem.system.bodies().len())
            .map(|b| rotation_steps::ancestor_dofs(&problem.system, b))
            .collect();
        let (custom_rows, row) = super::custom::layout_rows(&problem, &layout, start, row)
            .map_err(ProblemError::Invalid)?;
        let coupling = problem.system.coordinate_coupling();
        let mut t = Transcription {
            path_rows,
            step_rows,
            rotation_rows,
            body_dofs,
            coupling,
            custom_rows,
            custom_scales: Vec::new(),
            rotational: super::quality::rotational_dofs(&problem.system),
            scaling: ScalingFactors {
                objective: 1.0,
                dynamics: 1.0,
                target: 1.0,
                reference_torque: 1.0,
                reference_length: 1.0,
            },
            problem,
            dynamics,
            layout,
            dynamics_rows: rows,
            final_rows,
            constraint_count: row,
            jacobian_structure: Vec::new(),
            hessian_structure: Vec::new(),
            hessian_index: HashMap::new(),
            hessian_sequence: Vec::new(),
            start: Vec::new(),
            use_scaling: true,
            cache: None,
            last_good: None,
        };
        let mut x0 = vec![0.0; t.layout.len()];
        start.to_x(&t.layout, &mut x0);
        t.start = x0;
        // Sparsity from one structural pass at the start (entries are emitted whatever
        // their values).
        let mut jac = Vec::new();
        t.emit_jacobian(start, &mut |r, var, _| {
            if let Some(c) = t.layout.index(var) {
                jac.push((r, c));
            }
        });
        t.jacobian_structure = jac;
        let mut pattern = HessianPattern::new(&t.layout);
        t.add_hessian(start, 1.0, &vec![1.0; t.constraint_count], &mut pattern);
        t.hessian_structure = pattern.entries;
        t.hessian_index = pattern.index;
        t.hessian_sequence = pattern.sequence;
        t.scaling = t.automatic_scaling(start);
        t.custom_scales = t.custom_row_scales(start);
        t.check_scales()?;
        Ok(t)
    }

    /// Turns the automatic scaling off (for derivative checks in unscaled units).
    pub fn without_scaling(mut self) -> Self {
        self.use_scaling = false;
        self
    }

    /// The problem.
    pub fn problem(&self) -> &OptimalControlProblem {
        &self.problem
    }

    /// The variable layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The scaling factors in use.
    pub fn scaling_factors(&self) -> &ScalingFactors {
        &self.scaling
    }

    /// M, grad V, springs.
    pub fn dynamics(&self) -> &ReducedDynamics {
        &self.dynamics
    }

    /// The criteria's context.
    pub fn context(&self) -> Context<'_> {
        Context {
            system: &self.problem.system,
            dynamics: &self.dynamics,
        }
    }

    /// The last point at which the callbacks evaluated the trajectory with finite numbers
    /// (what a solve stopped by an evaluation error has reached).
    pub fn last_good_point(&self) -> Option<&[f64]> {
        self.last_good.as_deref()
    }

    /// The trajectory at x.
    pub fn iterate(&self, x: &[f64]) -> Iterate {
        Iterate::from_x(&self.problem, &self.layout, x)
    }

    /// The final-condition components handed to Ipopt (0 = x, 1 = y, 2 = z) of the first
    /// target point.
    pub fn target_components(&self) -> Vec<usize> {
        self.target_components_of_all()
            .into_iter()
            .next()
            .unwrap_or_default()
    }

    /// The components handed to Ipopt of every target point, in target order.
    pub fn target_components_of_all(&self) -> Vec<Vec<usize>> {
        match &self.final_rows {
            FinalRows::Points { targets, .. } => {
                targets.iter().map(|t| t.components.clone()).collect()
            }
            _ => Vec::new(),
        }
    }

    /// The variable factors 1/unit (1/tau_ref for torques, 1/L for translations, 1 for
    /// angles) that [`crate::ocp::solve`] applies with [`crate::ipopt::Scaled::with_variables`];
    /// [`Problem::scaling`] leaves variables unscaled (Ipopt's user scaling then behaves as
    /// it always did for a direct solve).
    pub fn variable_scaling(&self) -> Vec<f64> {
        self.variable_units(self.scaling.reference_torque, self.scaling.reference_length)
            .iter()
            .map(|u| 1.0 / u)
            .collect()
    }

    /// Refuses problems whose own scales lie outside [`super::problem::SCALE_RANGE`].
    fn check_scales(&self) -> Result<(), ProblemError> {
        let (lo, hi) = super::problem::SCALE_RANGE;
        let s = &self.scaling;
        // The criterion is a square of torques (or of motion): its range is the square.
        let checks = [
            (
                "the reference torque",
                s.reference_torque,
                "masses (density or mass), gravity, or the joints' stiffness and damping",
                lo,
                hi,
            ),
            (
                "the system's size",
                s.reference_length,
                "the bodies' lengths",
                lo,
                hi,
            ),
            (
                "the criterion's scale",
                1.0 / s.objective,
                "masses, lengths and the duration",
                lo * lo,
                hi * hi,
            ),
        ];
        for (what, v, fix, lo, hi) in checks {
            let unscaled = what == "the criterion's scale" && s.objective == 1.0;
            if !(unscaled || v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(ProblemError::Invalid(format!(
                    "{what} is {v:e} (SI units), outside [{lo:e}, {hi:e}] where the scaled NLP is representable: change {fix}"
                )));
            }
        }
        Ok(())
    }

    /// L: see [`reference_length`].
    fn reference_length(&self, start: &Iterate) -> f64 {
        reference_length(&self.problem, start)
    }

    /// tau_ref: see [`reference_torque`].
    fn reference_torque(&self, start: &Iterate, length: f64) -> f64 {
        reference_torque(&self.problem, &self.dynamics, start, length)
    }

    /// The natural unit of every variable: 1 rad, L for translations, tau_ref for torques,
    /// tau_ref / L for forces.
    fn variable_units(&self, tau_ref: f64, length: f64) -> Vec<f64> {
        let rotational = super::quality::rotational_dofs(&self.problem.system);
        let mut units = vec![1.0; self.layout.len()];
        for n in 0..=self.layout.intervals {
            for (i, &rot) in rotational.iter().enumerate() {
                if let Some(j) = self.layout.index(Var::U(n, i)) {
                    units[j] = if rot { 1.0 } else { length };
                }
                if n < self.layout.intervals {
                    if let Some(j) = self.layout.index(Var::Tau(n, i)) {
                        units[j] = if rot { tau_ref } else { tau_ref / length };
                    }
                }
            }
        }
        units
    }

    /// The factor of each custom row: 1 / max_j |dg_r/dx_j (x_0)| s_j, with s_j the natural
    /// unit of variable j (1 rad, L, tau_ref, tau_ref / L), i.e. the row's largest change
    /// for a unit change of one variable at the start; 1 where the row does not move.
    /// A magnitude of the row itself, so a constraint written in other units (metres or
    /// micrometres) is the same scaled row.
    fn custom_row_scales(&self, start: &Iterate) -> Vec<f64> {
        let (Some(first), Some(last)) = (self.custom_rows.first(), self.custom_rows.last()) else {
            return Vec::new();
        };
        let base = first.first_row;
        let units =
            self.variable_units(self.scaling.reference_torque, self.scaling.reference_length);
        let mut top = vec![0.0f64; last.first_row + last.count - base];
        super::custom::emit_jacobian(&self.problem, &self.custom_rows, start, &mut |r, var, v| {
            if let Some(j) = self.layout.index(var) {
                top[r - base] = top[r - base].max(v.abs() * units[j]);
            }
        });
        top.iter()
            .map(|&t| {
                if t.is_finite() && t > 0.0 {
                    1.0 / t
                } else {
                    1.0
                }
            })
            .collect()
    }

    fn automatic_scaling(&self, start: &Iterate) -> ScalingFactors {
        let length = self.reference_length(start);
        let tau_ref = self.reference_torque(start, length);
        let f0 = self.problem.criterion.value(&self.context(), start).abs();
        // The largest change of J that a unit change of one variable makes: for stiff
        // criteria (the jerks) this exceeds |J| by orders of magnitude, and scaling by
        // 1/|J| alone would put the scaled dual infeasibility's rounding floor above tol.
        let mut grad = vec![0.0; self.layout.len()];
        for (w, term) in &self.problem.criterion.terms {
            let mut sink = DenseGradient {
                layout: &self.layout,
                values: &mut grad,
                scale: *w,
            };
            term.gradient(&self.context(), start, &mut sink);
        }
        let units = self.variable_units(tau_ref, length);
        let sensitivity = grad
            .iter()
            .zip(&units)
            .map(|(g, s)| g.abs() * s)
            .fold(0.0f64, f64::max);
        let f_ref = f0.max(sensitivity);
        let target = match &self.final_rows {
            FinalRows::Points { targets, .. } => {
                1.0 / targets
                    .iter()
                    .map(|t| t.position.norm())
                    .fold(1e-3 * length, f64::max)
            }
            _ => 1.0 / length,
        };
        ScalingFactors {
            objective: if f_ref.is_finite() && f_ref > 0.0 {
                1.0 / f_ref
            } else {
                1.0
            },
            dynamics: 1.0 / (self.problem.dt() * tau_ref),
            target,
            reference_torque: tau_ref,
            reference_length: length,
        }
    }

    /// Residuals of every constraint row at the iterate (g(x) - rhs), unscaled.
    pub fn constraint_residuals(&self, it: &Iterate) -> Vec<f64> {
        let mut g = vec![0.0; self.constraint_count];
        self.residuals_into(it, &mut g);
        g
    }

    /// [`Transcription::constraint_residuals`] written into `g` (one entry per row).
    fn residuals_into(&self, it: &Iterate, g: &mut [f64]) {
        for rows in &self.dynamics_rows {
            let d = rows.rhs.len();
            let out = &mut g[rows.first_row..rows.first_row + d];
            self.dynamics
                .value_into(&rows.term, &it.around(rows.node, &rows.term), out);
            for (v, r) in out.iter_mut().zip(rows.rhs.iter()) {
                *v -= r;
            }
        }
        match &self.final_rows {
            FinalRows::None => {}
            FinalRows::Linear {
                rows,
                trace,
                first_row,
            } => {
                let q = &it.nodes[self.layout.intervals].q;
                let v = rows * q;
                for (r, x) in v.iter().enumerate() {
                    g[first_row + r] = *x;
                }
                g[first_row + rows.nrows()] = trace.dot(q);
            }
            FinalRows::Configuration { u, first_row } => {
                for i in 0..u.len() {
                    g[first_row + i] = it.u[self.layout.intervals][i] - u[i];
                }
            }
            FinalRows::Points { targets, .. } => {
                for t in targets {
                    let x = t
                        .point
                        .position(it.nodes[self.layout.intervals].q.as_slice());
                    for (r, &c) in t.components.iter().enumerate() {
                        g[t.first_row + r] = x[c] - t.position[c];
                    }
                }
            }
        }
        for pr in &self.path_rows {
            let pc = &self.problem.path_constraints[pr.constraint];
            g[pr.row] = pc
                .direction
                .dot(&pc.point.position(it.nodes[pr.node].q.as_slice()));
        }
        for sr in &self.step_rows {
            g[sr.row] = it.u[sr.node + 1][sr.dof] - it.u[sr.node][sr.dof];
        }
        for rr in &self.rotation_rows {
            g[rr.row] = rotation_steps::trace(
                it.nodes[rr.node].q.as_slice(),
                it.nodes[rr.node + 1].q.as_slice(),
                rr.body,
            );
        }
        super::custom::residuals(&self.problem, &self.custom_rows, it, g);
    }

    /// The largest violation of the path constraints along the trajectory (0: all hold).
    pub fn path_violation(&self, it: &Iterate) -> f64 {
        self.path_rows
            .iter()
            .map(|pr| {
                let pc = &self.problem.path_constraints[pr.constraint];
                let v = pc
                    .direction
                    .dot(&pc.point.position(it.nodes[pr.node].q.as_slice()));
                (pc.lower - v).max(v - pc.upper).max(0.0)
            })
            .fold(0.0, f64::max)
    }

    /// Which rows are the DEL rows, momentum rows and final rows: (first row, count, kind).
    pub fn row_groups(&self) -> Vec<(usize, usize, &'static str)> {
        let d = self.layout.dofs;
        let mut out: Vec<(usize, usize, &'static str)> = self
            .dynamics_rows
            .iter()
            .map(|r| {
                let kind = if r.term == ReducedTerm::discrete_euler_lagrange(self.problem.dt()) {
                    "del"
                } else if r.node == 0 {
                    "initial_momentum"
                } else {
                    "final_momentum"
                };
                (r.first_row, d, kind)
            })
            .collect();
        match &self.final_rows {
            FinalRows::None => {}
            FinalRows::Configuration { first_row, .. } => out.push((*first_row, d, "target")),
            FinalRows::Linear {
                rows, first_row, ..
            } => {
                out.push((*first_row, rows.nrows(), "target"));
                out.push((first_row + rows.nrows(), 1, "target_bound"));
            }
            FinalRows::Points { targets, first_row } => out.push((
                *first_row,
                targets.iter().map(|t| t.components.len()).sum(),
                "target",
            )),
        }
        if let Some(first) = self.path_rows.first() {
            out.push((first.row, self.path_rows.len(), "path"));
        }
        if let Some(first) = self.step_rows.first() {
            out.push((first.row, self.step_rows.len(), "step"));
        }
        if let Some(first) = self.rotation_rows.first() {
            out.push((first.row, self.rotation_rows.len(), "rotation_step"));
        }
        if let (Some(first), Some(last)) = (self.custom_rows.first(), self.custom_rows.last()) {
            let count = last.first_row + last.count - first.first_row;
            out.push((first.first_row, count, "custom"));
        }
        out
    }

    fn row_scale(&self, row: usize) -> f64 {
        if !self.use_scaling {
            return 1.0;
        }
        if let Some(c) = self.custom_rows.first().filter(|c| row >= c.first_row) {
            return self.custom_scales[row - c.first_row];
        }
        if self.step_rows.first().is_some_and(|p| row >= p.row)
            || self.rotation_rows.first().is_some_and(|p| row >= p.row)
        {
            return 1.0;
        }
        if self.path_rows.first().is_some_and(|p| row >= p.row) {
            return self.scaling.target;
        }
        let translational = |dof: usize| !self.rotational[dof];
        match &self.final_rows {
            FinalRows::Points { first_row, .. } if row >= *first_row => self.scaling.target,
            FinalRows::Configuration { first_row, .. } if row >= *first_row => {
                let dof = row - first_row;
                if translational(dof) {
                    self.scaling.target
                } else {
                    1.0
                }
            }
            _ => {
                // The dynamics rows come in groups of d, one per coordinate.
                let dof = row % self.layout.dofs;
                if translational(dof) {
                    self.scaling.dynamics * self.scaling.reference_length
                } else {
                    self.scaling.dynamics
                }
            }
        }
    }

    /// Emits (row, variable, value) of every Jacobian entry in a fixed order.
    fn emit_jacobian(&self, it: &Iterate, emit: &mut dyn FnMut(usize, Var, f64)) {
        let n = self.layout.intervals;
        thread_local! {
            /// The blocks de_n/du_{n+z}, z = -1, 0, 1, reused from row to row.
            static BLOCKS: std::cell::RefCell<[DMatrix<f64>; 3]> =
                std::cell::RefCell::new(std::array::from_fn(|_| DMatrix::zeros(0, 0)));
        }
        BLOCKS.with_borrow_mut(|blocks| {
            for rows in &self.dynamics_rows {
                let at = it.around(rows.node, &rows.term);
                self.dynamics.du_blocks_into(&rows.term, &at, blocks);
                let d = rows.rhs.len();
                for z in rows.term.node_offsets() {
                    let (m, block) = ((rows.node as isize + z) as usize, &blocks[(z + 1) as usize]);
                    for i in 0..d {
                        for j in 0..d {
                            if self.coupling.on_one_root_path(i, j) {
                                emit(rows.first_row + i, Var::U(m, j), block[(i, j)]);
                            }
                        }
                    }
                }
                for &(z, b) in &rows.term.torque {
                    let m = (rows.node as isize + z) as usize;
                    for i in 0..d {
                        emit(rows.first_row + i, Var::Tau(m, i), b);
                    }
                }
            }
        });
        match &self.final_rows {
            FinalRows::None => {}
            FinalRows::Linear {
                rows,
                trace,
                first_row,
            } => {
                let jac = rows * &it.nodes[n].jacobian;
                for r in 0..jac.nrows() {
                    for j in 0..jac.ncols() {
                        emit(first_row + r, Var::U(n, j), jac[(r, j)]);
                    }
                }
                let jt = it.nodes[n].jacobian.tr_mul(trace);
                for (j, v) in jt.iter().enumerate() {
                    emit(first_row + rows.nrows(), Var::U(n, j), *v);
                }
            }
            FinalRows::Configuration { u, first_row } => {
                for i in 0..u.len() {
                    emit(first_row + i, Var::U(n, i), 1.0);
                }
            }
            FinalRows::Points { targets, .. } => {
                for t in targets {
                    let node = &it.nodes[n];
                    for (r, &c) in t.components.iter().enumerate() {
                        for j in 0..node.dofs() {
                            emit(
                                t.first_row + r,
                                Var::U(n, j),
                                t.point.jacobian_entry(node, c, j),
                            );
                        }
                    }
                }
            }
        }
        for pr in &self.path_rows {
            let pc = &self.problem.path_constraints[pr.constraint];
            let jac = pc.point.jacobian(&it.nodes[pr.node]).transpose() * pc.direction;
            for (j, v) in jac.iter().enumerate() {
                emit(pr.row, Var::U(pr.node, j), *v);
            }
        }
        for sr in &self.step_rows {
            emit(sr.row, Var::U(sr.node, sr.dof), -1.0);
            emit(sr.row, Var::U(sr.node + 1, sr.dof), 1.0);
        }
        self.emit_rotation_jacobian(it, emit);
        super::custom::emit_jacobian(&self.problem, &self.custom_rows, it, emit);
    }

    /// dc/du_n = DF(u_n)^T S_b q_{n+1} and dc/du_{n+1} = DF(u_{n+1})^T S_b q_n of every
    /// body-rotation row, on the coordinates the body depends on.
    fn emit_rotation_jacobian(&self, it: &Iterate, emit: &mut dyn FnMut(usize, Var, f64)) {
        for rr in &self.rotation_rows {
            let dirs = rotation_steps::directors(rr.body);
            for (node, other) in [(rr.node, rr.node + 1), (rr.node + 1, rr.node)] {
                let (jac, q) = (&it.nodes[node].jacobian, &it.nodes[other].q);
                for &j in &self.body_dofs[rr.body] {
                    let v: f64 = dirs.clone().map(|c| jac[(c, j)] * q[c]).sum();
                    emit(rr.row, Var::U(node, j), v);
                }
            }
        }
    }

    /// sum_rows lambda_r Hess c_r of the body-rotation rows: per node n the contraction of
    /// D^2 F(u_n) with w_n = sum_b lambda (S_b q_{n-1} + S_b q_{n+1}), and per step the
    /// block DF(u_n)^T (sum_b lambda_{n,b} S_b) DF(u_{n+1}).
    fn add_rotation_hessian(&self, it: &Iterate, lambda: &[f64], sink: &mut dyn HessianSink) {
        if self.rotation_rows.is_empty() {
            return;
        }
        /// w_n, the step sums s_n, and the d x d block and nq x d product of one step.
        type Work = (
            Vec<DVector<f64>>,
            Vec<DVector<f64>>,
            DMatrix<f64>,
            DMatrix<f64>,
        );
        thread_local! {
            static WORK: std::cell::RefCell<Work> = std::cell::RefCell::new((
                Vec::new(),
                Vec::new(),
                DMatrix::zeros(0, 0),
                DMatrix::zeros(0, 0),
            ));
        }
        let n = self.layout.intervals;
        let (nq, d) = (it.nodes[0].q.len(), self.layout.dofs);
        WORK.with_borrow_mut(|(w, cross, block, scaled)| {
            for (list, len) in [(&mut *w, n + 1), (&mut *cross, n)] {
                list.resize_with(len, || DVector::zeros(nq));
                for v in list.iter_mut() {
                    if v.len() != nq {
                        *v = DVector::zeros(nq);
                    }
                    v.fill(0.0);
                }
            }
            for rr in &self.rotation_rows {
                let l = lambda[rr.row];
                for c in rotation_steps::directors(rr.body) {
                    w[rr.node][c] += l * it.nodes[rr.node + 1].q[c];
                    w[rr.node + 1][c] += l * it.nodes[rr.node].q[c];
                    cross[rr.node][c] += l;
                }
            }
            for (node, wn) in w.iter().enumerate() {
                it.nodes[node].hessian_contracted_into(wn, block);
                add_u_block(sink, node, node, block, 1.0);
            }
            if scaled.shape() != (nq, d) {
                *scaled = DMatrix::zeros(nq, d);
            }
            if block.shape() != (d, d) {
                *block = DMatrix::zeros(d, d);
            }
            for (node, s) in cross.iter().enumerate() {
                let next = &it.nodes[node + 1].jacobian;
                for k in 0..d {
                    for c in 0..nq {
                        scaled[(c, k)] = s[c] * next[(c, k)];
                    }
                }
                it.nodes[node].jacobian.tr_mul_to(scaled, block);
                add_u_block(sink, node, node + 1, block, 1.0);
            }
        });
    }

    /// Adds sigma Hess J + sum_r lambda_r Hess g_r (both unscaled) to the sink.
    fn add_hessian(&self, it: &Iterate, sigma: f64, lambda: &[f64], all: &mut dyn HessianSink) {
        let ctx = self.context();
        struct Scaled<'s> {
            inner: &'s mut dyn HessianSink,
            factor: f64,
        }
        impl HessianSink for Scaled<'_> {
            fn add(&mut self, a: Var, b: Var, value: f64) {
                self.inner.add(a, b, self.factor * value);
            }
        }
        for (w, term) in &self.problem.criterion.terms {
            let mut scaled = Scaled {
                inner: all,
                factor: sigma * w,
            };
            term.hessian(&ctx, it, &mut self.masked(&mut scaled, term.coupling()));
        }
        // Every other term below but the custom rows couples root paths only.
        let sink = &mut self.masked(all, TermCoupling::RootPaths);
        self.add_dynamics_hessian(it, lambda, sink);
        if let FinalRows::Linear {
            rows,
            trace,
            first_row,
        } = &self.final_rows
        {
            let n = self.layout.intervals;
            let lam = DVector::from_column_slice(&lambda[*first_row..first_row + rows.nrows()]);
            let w = rows.tr_mul(&lam) + trace * lambda[first_row + rows.nrows()];
            let block = it.nodes[n].hessian_contracted(&w);
            add_u_block(sink, n, n, &block, 1.0);
        }
        if let FinalRows::Points { targets, .. } = &self.final_rows {
            thread_local! {
                static BLOCK: std::cell::RefCell<DMatrix<f64>> =
                    std::cell::RefCell::new(DMatrix::zeros(0, 0));
            }
            let n = self.layout.intervals;
            BLOCK.with_borrow_mut(|block| {
                for t in targets {
                    let mut w = Vector3::zeros();
                    for (r, &c) in t.components.iter().enumerate() {
                        w[c] = lambda[t.first_row + r];
                    }
                    t.point.hessian_contracted_into(&it.nodes[n], &w, block);
                    add_u_block(sink, n, n, block, 1.0);
                }
            });
        }
        for pr in &self.path_rows {
            let pc = &self.problem.path_constraints[pr.constraint];
            let block = pc
                .point
                .hessian_contracted(&it.nodes[pr.node], &(pc.direction * lambda[pr.row]));
            add_u_block(sink, pr.node, pr.node, &block, 1.0);
        }
        self.add_rotation_hessian(it, lambda, sink);
        super::custom::add_hessian(&self.problem, &self.custom_rows, it, lambda, all);
    }

    /// sum_rows lambda_r Hess c_r of the dynamics rows (DEL and momentum targets), each
    /// row's blocks in storage reused from row to row and call to call.
    fn add_dynamics_hessian(&self, it: &Iterate, lambda: &[f64], sink: &mut dyn HessianSink) {
        /// The row's multipliers and its Hessian blocks.
        type Work = (DVector<f64>, Vec<((isize, isize), DMatrix<f64>)>);
        thread_local! {
            static WORK: std::cell::RefCell<Work> =
                std::cell::RefCell::new((DVector::zeros(0), Vec::new()));
        }
        WORK.with_borrow_mut(|(mu, blocks)| {
            let d = self.layout.dofs;
            for rows in &self.dynamics_rows {
                if mu.len() != d {
                    *mu = DVector::zeros(d);
                }
                mu.copy_from_slice(&lambda[rows.first_row..rows.first_row + d]);
                let at = it.around(rows.node, &rows.term);
                let k =
                    self.dynamics
                        .hessian_into(&self.problem.system, &rows.term, &at, mu, blocks);
                for ((z1, z2), block) in &blocks[..k] {
                    let n1 = (rows.node as isize + z1) as usize;
                    let n2 = (rows.node as isize + z2) as usize;
                    add_u_block(sink, n1, n2, block, 1.0);
                }
            }
        });
    }

    /// `sink` restricted to the pairs of joint coordinates that `coupling` allows;
    /// entries of other variables pass unchanged.
    fn masked<'s>(
        &'s self,
        sink: &'s mut dyn HessianSink,
        coupling: TermCoupling,
    ) -> TreeMasked<'s> {
        TreeMasked {
            inner: sink,
            tree: &self.coupling,
            coupling,
        }
    }

    /// The iterate at x, computed once per new x: the cached one is moved to x in place
    /// ([`Iterate::update_from_x`]), so a callback at a new x allocates nothing here.
    fn cached(&mut self, x: &[f64]) -> &Iterate {
        match &mut self.cache {
            Some((cx, _)) if cx.as_slice() == x => {}
            Some((cx, it)) => {
                cx.copy_from_slice(x);
                it.update_from_x(&self.problem, &self.layout, x);
                self.note_if_good(x);
            }
            None => {
                self.cache = Some((x.to_vec(), self.iterate(x)));
                self.note_if_good(x);
            }
        }
        &self.cache.as_ref().expect("filled above").1
    }

    /// Keeps x as the last good point when it and the cached iterate's q are finite.
    fn note_if_good(&mut self, x: &[f64]) {
        let Some((_, it)) = &self.cache else {
            return;
        };
        if it.nodes.iter().all(|n| n.q.iter().all(|v| v.is_finite()))
            && x.iter().all(|v| v.is_finite())
        {
            match &mut self.last_good {
                Some(good) => good.copy_from_slice(x),
                None => self.last_good = Some(x.to_vec()),
            }
        }
    }
}

/// A Hessian sink that drops the entries H(v_{m,i}, v_{m',j}) (v = u or tau) of coordinates i, j off a
/// mask: on different branches of the tree (the dynamics, terms of one body point), or
/// in different components (the kinetic energy), where they vanish identically.
struct TreeMasked<'s> {
    inner: &'s mut dyn HessianSink,
    tree: &'s CoordinateCoupling,
    coupling: TermCoupling,
}

impl HessianSink for TreeMasked<'_> {
    fn add(&mut self, a: Var, b: Var, value: f64) {
        // A torque tau_i acts on coordinate i: its pairs are masked as the coordinate's.
        let coordinate = |v: Var| match v {
            Var::U(_, i) | Var::Tau(_, i) => i,
        };
        let (i, j) = (coordinate(a), coordinate(b));
        let kept = match self.coupling {
            TermCoupling::RootPaths => self.tree.on_one_root_path(i, j),
            TermCoupling::Components => self.tree.same_component(i, j),
            TermCoupling::All => true,
        };
        if kept {
            self.inner.add(a, b, value);
        }
    }
}

/// The configurations at which a point's motion is sampled: u_0 and seeded random
/// configurations within the bounds.
fn sample_configurations(problem: &OptimalControlProblem) -> Vec<Vec<f64>> {
    let mut samples = vec![problem.initial.u.clone()];
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    for _ in 0..8 {
        samples.push(
            problem
                .joint_bounds
                .iter()
                .map(|&(lo, hi)| {
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    let r = (state >> 11) as f64 / (1u64 << 53) as f64;
                    let (lo, hi) = (lo.max(-3.0), hi.min(3.0));
                    lo + r * (hi - lo)
                })
                .collect(),
        );
    }
    samples
}

/// Whether a . x(u) depends on u (at the sampled configurations), and its value at u_0.
fn moving_direction(
    problem: &OptimalControlProblem,
    point: &BodyPoint,
    a: &Vector3<f64>,
) -> (bool, f64) {
    use crate::mechanics::NodalKinematics;
    let mut first = None;
    let mut moving = false;
    for u in sample_configurations(problem) {
        let node = NodalKinematics::new(&problem.system, &u);
        let v = a.dot(&point.position(node.q.as_slice()));
        let slope = (point.jacobian(&node).transpose() * a).amax();
        if slope > 1e-14 || first.is_some_and(|f: f64| (f - v).abs() > 1e-14) {
            moving = true;
        }
        first.get_or_insert(v);
    }
    (moving, first.expect("at least one sample"))
}

/// L: the largest centre-of-mass distance from the origin at u_0, or the largest
/// radius of gyration sqrt(tr J / m) of a body.
pub(crate) fn reference_length(problem: &OptimalControlProblem, start: &Iterate) -> f64 {
    let q = &start.nodes[0].q;
    let mut l = 0.0f64;
    for (k, body) in problem.system.bodies().iter().enumerate() {
        let phi = nalgebra::Vector3::new(q[12 * k], q[12 * k + 1], q[12 * k + 2]);
        l = l.max(phi.norm());
        let e = &body.euler;
        l = l.max((2.0 * (e[0] + e[1] + e[2]) / body.mass).sqrt());
    }
    if l.is_finite() && l > 0.0 {
        l
    } else {
        1.0
    }
}

/// tau_ref: the inverse dynamics of the start (the DEL rows with zero torques divided by
/// dt: what dt/2 (tau_{n-1} + tau_n) must balance), with the inertial floor.
pub(crate) fn reference_torque(
    problem: &OptimalControlProblem,
    dynamics: &ReducedDynamics,
    start: &Iterate,
    length: f64,
) -> f64 {
    let d = problem.dofs();
    let rotational = super::quality::rotational_dofs(&problem.system);
    let bare = Iterate::new(
        problem,
        start.u.clone(),
        vec![vec![0.0; d]; start.intervals()],
    );
    let del = ReducedTerm::discrete_euler_lagrange(problem.dt());
    let mut tau = 0.0f64;
    for node in 1..problem.intervals {
        let e = dynamics.value(&del, &bare.around(node, &del));
        for (i, v) in e.iter().enumerate() {
            // A force on a translation does tau = F L of torque.
            let unit = if rotational[i] { 1.0 } else { length };
            tau = tau.max(v.abs() * unit / problem.dt());
        }
    }
    let static_torque = start.nodes[0].jacobian.tr_mul(&dynamics.potential_gradient);
    for (i, v) in static_torque.iter().enumerate() {
        tau = tau.max(v.abs() * if rotational[i] { 1.0 } else { length });
    }
    let inertia = problem
        .system
        .reduced_mass(&start.nodes[0])
        .symmetric_eigenvalues()
        .amax();
    let t = problem.duration;
    let floor = inertia / (t * t);
    let tau = tau.max(floor);
    if tau.is_finite() && tau > 0.0 {
        tau
    } else {
        1.0
    }
}

/// The components of a point target that depend on u (sampled at the start and at seeded
/// random configurations within the bounds); a component that never moves must already
/// sit at its target.
pub(crate) fn moving_components(
    problem: &OptimalControlProblem,
    point: &BodyPoint,
    position: &Vector3<f64>,
) -> Result<Vec<usize>, ProblemError> {
    let mut kept = Vec::new();
    for c in 0..3 {
        let (moving, x) = moving_direction(problem, point, &Vector3::ith(c, 1.0));
        if moving {
            kept.push(c);
        } else if (x - position[c]).abs() > 1e-12 {
            return Err(ProblemError::Invalid(format!(
                "target component {} = {} cannot be reached: the point's {} coordinate is {} for every configuration",
                ["x", "y", "z"][c],
                position[c],
                ["x", "y", "z"][c],
                x
            )));
        }
    }
    Ok(kept)
}

impl Problem for Transcription {
    fn num_variables(&self) -> usize {
        self.layout.len()
    }

    fn num_constraints(&self) -> usize {
        self.constraint_count
    }

    fn variable_bounds(&self, x_l: &mut [f64], x_u: &mut [f64]) {
        for n in 0..=self.layout.intervals {
            for (i, &(lo, hi)) in self.problem.joint_bounds.iter().enumerate() {
                if let Some(j) = self.layout.index(Var::U(n, i)) {
                    x_l[j] = lo;
                    x_u[j] = hi;
                }
            }
        }
        for n in 0..self.layout.intervals {
            for (i, &(lo, hi)) in self.problem.torque_bounds.iter().enumerate() {
                let j = self
                    .layout
                    .index(Var::Tau(n, i))
                    .expect("torques are variables");
                x_l[j] = lo;
                x_u[j] = hi;
            }
        }
    }

    fn constraint_bounds(&self, g_l: &mut [f64], g_u: &mut [f64]) {
        g_l.fill(0.0);
        g_u.fill(0.0);
        for pr in &self.path_rows {
            let pc = &self.problem.path_constraints[pr.constraint];
            g_l[pr.row] = pc.lower;
            g_u[pr.row] = pc.upper;
        }
        if let Some(bound) = self.problem.max_step {
            for sr in &self.step_rows {
                g_l[sr.row] = -bound;
                g_u[sr.row] = bound;
            }
            for rr in &self.rotation_rows {
                g_l[rr.row] = rotation_steps::trace_lower_bound(bound);
                g_u[rr.row] = f64::INFINITY;
            }
        }
        if let FinalRows::Linear {
            rows, first_row, ..
        } = &self.final_rows
        {
            g_l[first_row + rows.nrows()] = super::problem::ORIENTATION_TRACE_LOWER;
            g_u[first_row + rows.nrows()] = f64::INFINITY;
        }
        super::custom::bounds(&self.problem, &self.custom_rows, g_l, g_u);
    }

    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.start);
    }

    fn objective(&mut self, x: &[f64], _new_x: bool) -> Option<f64> {
        self.cached(x);
        let it = &self.cache.as_ref()?.1;
        Some(self.problem.criterion.value(&self.context(), it))
    }

    fn objective_gradient(&mut self, x: &[f64], _new_x: bool, grad: &mut [f64]) -> bool {
        self.cached(x);
        let it = &self.cache.as_ref().expect("cached").1;
        grad.fill(0.0);
        let ctx = self.context();
        for (w, term) in &self.problem.criterion.terms {
            let mut sink = DenseGradient {
                layout: &self.layout,
                values: grad,
                scale: *w,
            };
            term.gradient(&ctx, it, &mut sink);
        }
        true
    }

    fn constraints(&mut self, x: &[f64], _new_x: bool, g: &mut [f64]) -> bool {
        self.cached(x);
        let it = &self.cache.as_ref().expect("cached").1;
        self.residuals_into(it, g);
        true
    }

    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.jacobian_structure.clone()
    }

    fn jacobian_values(&mut self, x: &[f64], _new_x: bool, values: &mut [f64]) -> bool {
        self.cached(x);
        let it = &self.cache.as_ref().expect("cached").1;
        let mut k = 0;
        let layout = &self.layout;
        self.emit_jacobian(it, &mut |_, var, v| {
            if layout.index(var).is_some() {
                values[k] = v;
                k += 1;
            }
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
        obj_factor: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> bool {
        self.cached(x);
        let it = &self.cache.as_ref().expect("cached").1;
        values.fill(0.0);
        let mut sink = HessianSequence {
            layout: &self.layout,
            sequence: &self.hessian_sequence,
            index: &self.hessian_index,
            values,
            next: 0,
        };
        self.add_hessian(it, obj_factor, lambda, &mut sink);
        true
    }

    fn scaling(&self) -> Option<Scaling> {
        if !self.use_scaling {
            return None;
        }
        Some(Scaling {
            objective: self.scaling.objective,
            variables: None,
            constraints: Some(
                (0..self.constraint_count)
                    .map(|r| self.row_scale(r))
                    .collect(),
            ),
        })
    }
}
