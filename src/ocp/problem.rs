//! The discrete optimal control problem of a multibody system, independent of any solver.
use super::criteria::Criterion;
use crate::mechanics::{BodyPoint, MultibodySystem};
use nalgebra::Vector3;
use thiserror::Error;

/// Where the motion must end.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// No final condition on the configuration.
    None,
    /// A body point must reach `position` at t_N: x(u_N) = position.
    Point {
        /// The point (a fingertip).
        point: BodyPoint,
        /// Where it must be \[m\].
        position: Vector3<f64>,
    },
    /// The final configuration u_N is given.
    Configuration(Vec<f64>),
    /// Several body points must reach their positions at t_N (a hand closing on an
    /// object: one fingertip per finger).
    Points(Vec<(BodyPoint, Vector3<f64>)>),
    /// Body `body`'s geometry frame must end at the rotation `rotation` (world frame):
    /// the three rows 1/2 vee(R_t^T R(q_N) - R(q_N)^T R_t) = 0 and the inequality
    /// tr(R_t^T R(q_N)) >= 1, all linear in q_N. The three rows alone also vanish at every
    /// rotation by pi from the target (R_t^T R symmetric); the inequality, 1 + 2 cos(angle)
    /// >= 1, excludes those and is inactive at the target (where the trace is 3).
    Orientation {
        /// The body.
        body: usize,
        /// The target rotation R_t.
        rotation: nalgebra::Matrix3<f64>,
    },
}

/// The rows C (3 x n) with C q = 1/2 vee(R_t^T R(q) - R(q)^T R_t), R(q) = [d_1 d_2 d_3] A^T
/// the geometry rotation of `body` (linear in its directors).
pub fn orientation_rows(
    system: &crate::mechanics::MultibodySystem,
    body: usize,
    rotation: &nalgebra::Matrix3<f64>,
) -> nalgebra::DMatrix<f64> {
    let n = system.coordinates();
    let mut c = nalgebra::DMatrix::zeros(3, n);
    let a = system.bodies()[body].principal_axes;
    for col in 0..9 {
        let (director, i) = (col / 3, col % 3);
        // dR/dq for q = (d_director)_i: R_{i j} += A_{j director}.
        let mut dr = nalgebra::Matrix3::zeros();
        for j in 0..3 {
            dr[(i, j)] = a[(j, director)];
        }
        let m = rotation.transpose() * dr;
        let skew = (m - m.transpose()) * 0.5;
        let e = [skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]];
        for (r, v) in e.iter().enumerate() {
            c[(r, 12 * body + 3 + col)] = *v;
        }
    }
    c
}

/// The row c (length n) with c . q = tr(R_t^T R(q)) = 1 + 2 cos(angle between R(q) and
/// R_t), R(q) = [d_1 d_2 d_3] A^T the geometry rotation of `body` (linear in its
/// directors): the orientation target's inequality row, c . q >= 1.
pub fn orientation_trace_row(
    system: &crate::mechanics::MultibodySystem,
    body: usize,
    rotation: &nalgebra::Matrix3<f64>,
) -> nalgebra::DVector<f64> {
    let mut c = nalgebra::DVector::zeros(system.coordinates());
    let a = system.bodies()[body].principal_axes;
    for col in 0..9 {
        let (director, i) = (col / 3, col % 3);
        // tr(R_t^T R) = sum_{i j} (R_t)_{i j} R_{i j}, dR_{i j}/d(d_director)_i = A_{j director}.
        c[12 * body + 3 + col] = (0..3).map(|j| rotation[(i, j)] * a[(j, director)]).sum();
    }
    c
}

/// The lower bound of the orientation target's trace row: tr(R_t^T R) >= 1 keeps the final
/// orientation within 90 deg of the target, away from the spurious roots at 180 deg.
pub const ORIENTATION_TRACE_LOWER: f64 = 1.0;

impl Target {
    /// Every (point, position) of a point target, in order (empty otherwise).
    pub fn points(&self) -> Vec<(&BodyPoint, &Vector3<f64>)> {
        match self {
            Target::Point { point, position } => vec![(point, position)],
            Target::Points(list) => list.iter().map(|(p, x)| (p, x)).collect(),
            _ => Vec::new(),
        }
    }

    /// The first target point (the one the reports and the Cartesian jerk follow).
    pub fn first_point(&self) -> Option<&BodyPoint> {
        self.points().first().map(|(p, _)| *p)
    }
}

/// The initial configuration: fixed, or free within the joint bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct InitialConfiguration {
    /// u_0 \[rad\] (the start value when free).
    pub u: Vec<f64>,
    /// Whether u_0 is an optimisation variable (within the joint bounds).
    pub free: bool,
}

/// A DMOCC problem: the system, the time grid, boundary conditions, bounds and criterion.
#[derive(Clone, Debug)]
pub struct OptimalControlProblem {
    /// The multibody system.
    pub system: MultibodySystem,
    /// Final time T \[s\] (start at 0).
    pub duration: f64,
    /// Number N of time intervals; dt = T / N.
    pub intervals: usize,
    /// u_0.
    pub initial: InitialConfiguration,
    /// The left momentum pi_0 at t_0 (zeros: starts at rest). None leaves it free.
    pub initial_momentum: Option<Vec<f64>>,
    /// The right momentum pi_N at t_N (zeros: ends at rest). None leaves it free.
    pub final_momentum: Option<Vec<f64>>,
    /// Final condition.
    pub target: Target,
    /// Joint-angle bounds \[rad\], one (lower, upper) per degree of freedom, at every node.
    pub joint_bounds: Vec<(f64, f64)>,
    /// Joint-torque bounds \[N m\], one (lower, upper) per degree of freedom.
    pub torque_bounds: Vec<(f64, f64)>,
    /// What to minimise.
    pub criterion: Criterion,
    /// Workspace constraints on body points at every node n = 1..N, and at n = 0 when
    /// u_0 is free; a fixed u_0 must satisfy them itself ([`OptimalControlProblem::validate`]
    /// refuses one that does not).
    pub path_constraints: Vec<PathConstraint>,
    /// The per-step bound Delta \[rad\] on every rotational joint coordinate:
    /// |u_{n+1,i} - u_{n,i}| <= Delta for n = 0..N-1 (None: no bound). The midpoint rule
    /// has spurious roots for large steps (a body flipping by 180 deg in one step, full
    /// turns that the directors cannot see); the bound keeps the optimiser away from them.
    /// Default of the builder and the scenario files: [`DEFAULT_MAX_STEP_DEG`].
    pub max_step: Option<f64>,
    /// User-defined constraints lower <= g(values at node n) <= upper with derivatives by
    /// automatic differentiation ([`crate::ocp::custom`]; reduced transcription only).
    pub custom_constraints: Vec<crate::ocp::custom::CustomConstraint>,
}

/// The durations \[s\] for which the NLP is numerically meaningful.
pub const DURATION_RANGE: (f64, f64) = (1e-9, 1e9);

/// The range of the problem's own scales (the reference torque, the system's size; the
/// criterion's scale within its square) inside which the scaled NLP is representable in
/// f64: squares and products of its magnitudes neither overflow nor underflow.
pub const SCALE_RANGE: (f64, f64) = (1e-140, 1e140);

/// The default per-step bound on rotational joint coordinates \[deg\] (see
/// [`OptimalControlProblem::max_step`]); also the threshold above which the quality
/// section calls a step under-resolved.
pub const DEFAULT_MAX_STEP_DEG: f64 = 30.0;

/// A workspace constraint lower <= a . x(u_n) <= upper on a body point x at every node
/// n = 1..N (and n = 0 when u_0 is free; a fixed u_0 must satisfy it): a half-space (a point above a table: a = e_z, lower = table height) or,
/// three at a time, a box.
#[derive(Clone, Debug, PartialEq)]
pub struct PathConstraint {
    /// The constrained point.
    pub point: BodyPoint,
    /// The direction a (a unit normal for a half-space).
    pub direction: Vector3<f64>,
    /// Lower bound of a . x \[m\] (may be -inf).
    pub lower: f64,
    /// Upper bound of a . x \[m\] (may be +inf).
    pub upper: f64,
}

/// How far \[m\] a fixed u_0 may lie outside a path constraint (rounding).
pub const PATH_TOLERANCE: f64 = 1e-12;

/// Why a problem is not well formed.
#[derive(Debug, Error, PartialEq)]
pub enum ProblemError {
    /// A dimension does not match the system's degrees of freedom.
    #[error("{what} has {got} entries, the system has {dofs} degrees of freedom")]
    Dimension {
        /// Which field.
        what: &'static str,
        /// Its length.
        got: usize,
        /// Degrees of freedom.
        dofs: usize,
    },
    /// A number is out of range.
    #[error("{0}")]
    Invalid(String),
}

impl OptimalControlProblem {
    /// Time step dt = T / N.
    pub fn dt(&self) -> f64 {
        self.duration / self.intervals as f64
    }

    /// Degrees of freedom d.
    pub fn dofs(&self) -> usize {
        self.system.dofs()
    }

    /// The first path constraint that a fixed u_0 violates, as a message (None when u_0 is
    /// free, which puts the rows at n = 0 too, or when every constraint holds at u_0 to
    /// [`PATH_TOLERANCE`]).
    pub fn initial_path_violation(&self) -> Option<String> {
        if self.initial.free || self.path_constraints.is_empty() {
            return None;
        }
        let q0 = self.system.configuration_of(&self.initial.u);
        self.path_constraints.iter().enumerate().find_map(|(i, c)| {
            let v = c.direction.dot(&c.point.position(&q0));
            (v < c.lower - PATH_TOLERANCE || v > c.upper + PATH_TOLERANCE).then(|| {
                format!(
                    "path constraint {i}: the fixed initial posture violates it: a . x(u_0) = {v} m, outside [{}, {}] m (the rows hold at n = 1..N; a fixed u_0 must satisfy them itself)",
                    c.lower, c.upper
                )
            })
        })
    }

    /// Checks dimensions and ranges.
    pub fn validate(&self) -> Result<(), ProblemError> {
        let d = self.dofs();
        let dim = |what, got: usize| {
            if got == d {
                Ok(())
            } else {
                Err(ProblemError::Dimension { what, got, dofs: d })
            }
        };
        dim("initial.u", self.initial.u.len())?;
        dim("joint_bounds", self.joint_bounds.len())?;
        dim("torque_bounds", self.torque_bounds.len())?;
        if let Some(p) = &self.initial_momentum {
            dim("initial_momentum", p.len())?;
        }
        if let Some(p) = &self.final_momentum {
            dim("final_momentum", p.len())?;
        }
        if let Target::Configuration(u) = &self.target {
            dim("target configuration", u.len())?;
        }
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return Err(ProblemError::Invalid(format!(
                "duration T must be positive and finite, got {}",
                self.duration
            )));
        }
        if !(DURATION_RANGE.0..=DURATION_RANGE.1).contains(&self.duration) {
            return Err(ProblemError::Invalid(format!(
                "duration T = {:e} s lies outside [{:e}, {:e}] s, where the NLP's scales (dt^3 in the jerks, dt^-2 in the kinetic energy) stay representable",
                self.duration, DURATION_RANGE.0, DURATION_RANGE.1
            )));
        }
        if self.intervals < 4 {
            return Err(ProblemError::Invalid(format!(
                "N must be at least 4, got {}",
                self.intervals
            )));
        }
        for (what, bounds) in [
            ("joint", &self.joint_bounds),
            ("torque", &self.torque_bounds),
        ] {
            for (i, &(lo, hi)) in bounds.iter().enumerate() {
                if lo.is_nan() || hi.is_nan() || lo > hi {
                    return Err(ProblemError::Invalid(format!(
                        "{what} bounds of degree of freedom {i}: lower {lo} > upper {hi}"
                    )));
                }
            }
        }
        for (i, (&u, &(lo, hi))) in self.initial.u.iter().zip(&self.joint_bounds).enumerate() {
            if !(u.is_finite() && lo <= u && u <= hi) {
                return Err(ProblemError::Invalid(format!(
                    "initial angle {i} = {u} lies outside its bounds [{lo}, {hi}]"
                )));
            }
        }
        for (i, c) in self.path_constraints.iter().enumerate() {
            let n = c.direction.norm();
            if !(n.is_finite() && n > 0.0)
                || c.lower.is_nan()
                || c.upper.is_nan()
                || c.lower > c.upper
            {
                return Err(ProblemError::Invalid(format!(
                    "path constraint {i}: needs a finite nonzero direction and lower <= upper"
                )));
            }
        }
        if let Some(b) = self.max_step {
            if !(b.is_finite() && b > 0.0) {
                return Err(ProblemError::Invalid(format!(
                    "the per-step bound must be positive and finite, got {b} rad"
                )));
            }
        }
        if let Some(e) = self.initial_path_violation() {
            return Err(ProblemError::Invalid(e));
        }
        if self.criterion.terms.is_empty() {
            return Err(ProblemError::Invalid("the criterion has no terms".into()));
        }
        for (_, term) in &self.criterion.terms {
            term.check(self).map_err(ProblemError::Invalid)?;
        }
        for c in &self.custom_constraints {
            c.check(self).map_err(ProblemError::Invalid)?;
        }
        Ok(())
    }
}
