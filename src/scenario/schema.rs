//! The scenario file format (TOML), as serde structs. Unknown fields are errors.
//!
//! The schema is separate from the model types: [`super::convert()`] turns it into a
//! [`crate::ocp::OptimalControlProblem`], and that is where validation lives.
use serde::Deserialize;
use std::collections::BTreeMap;

/// A whole scenario file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Name (default: the file's stem).
    pub name: Option<String>,
    /// One sentence on what the scenario is.
    pub description: Option<String>,
    /// Gravitational acceleration in the world frame \[m/s^2\] (default 0, 0, -9.81).
    #[serde(default, deserialize_with = "super::exact::opt_array")]
    pub gravity: Option<[f64; 3]>,
    /// The bodies.
    pub bodies: Vec<BodySpec>,
    /// The joints (one per body; together a tree on the base).
    pub joints: Vec<JointSpec>,
    /// Time grid.
    pub time: TimeSpec,
    /// Boundary conditions.
    #[serde(default)]
    pub boundary: BoundarySpec,
    /// Final condition (none: free end).
    pub target: Option<TargetSpec>,
    /// Several point targets at once (`[[targets]]`, each with `body`, `position` and
    /// optionally `point`), e.g. one per fingertip of a hand; instead of `[target]`.
    pub targets: Option<Vec<TargetSpec>>,
    /// Workspace constraints on body points at every node (`[[path_constraints]]`).
    pub path_constraints: Option<Vec<PathConstraintSpec>>,
    /// Defaults for the joint torques.
    #[serde(default)]
    pub controls: ControlsSpec,
    /// What to minimise.
    pub criterion: CriterionSpec,
    /// Ipopt and multi-start settings.
    #[serde(default)]
    pub solver: SolverSpec,
    /// Muscle-tendon units (`[[muscles]]`): the joint torques become their net torques.
    #[serde(default)]
    pub muscles: Option<Vec<super::muscles::MuscleSpec>>,
    /// Activation dynamics and bounds of the muscles.
    #[serde(default)]
    pub activation: Option<super::muscles::ActivationSpec>,
    /// Reserve torques of a muscle-driven model.
    #[serde(default)]
    pub reserves: Option<super::muscles::ReservesSpec>,
    /// What the reports draw beyond what every model gets (`[report]`, see
    /// [`super::report`]).
    #[serde(default)]
    pub report: Option<super::report::ReportSpec>,
}

/// A rigid body.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Unique name.
    pub name: String,
    /// Its shape (in its geometry frame, extending along +e_2 from the origin).
    pub shape: ShapeSpec,
    /// Density \[kg/m^3\] (give this or `mass`).
    pub density: Option<f64>,
    /// Mass \[kg\] (give this or `density`).
    pub mass: Option<f64>,
}

/// A body's shape.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// Solid cylinder along e_2.
    Cylinder {
        /// Length \[m\].
        length: f64,
        /// Radius \[m\].
        radius: f64,
    },
    /// Solid cone along e_2, base at the origin (apex first when `apex_first`).
    Cone {
        /// Height \[m\].
        length: f64,
        /// Base radius \[m\].
        radius: f64,
        /// Apex at the origin instead of the base.
        #[serde(default)]
        apex_first: bool,
    },
    /// Solid box with edges (a1, a2, a3), spanning \[0, a2\] along e_2.
    Box {
        /// Edge lengths \[m\].
        #[serde(deserialize_with = "super::exact::array")]
        size: [f64; 3],
    },
    /// Solid sphere centred at the origin.
    Sphere {
        /// Radius \[m\].
        radius: f64,
    },
    /// Mass properties given directly (the body's `mass` is required).
    Given {
        /// Centre of mass in the geometry frame \[m\].
        #[serde(deserialize_with = "super::exact::array")]
        centre_of_mass: [f64; 3],
        /// Inertia tensor about the centre of mass, geometry frame \[kg m^2\].
        #[serde(deserialize_with = "super::exact::matrix3")]
        inertia: [[f64; 3]; 3],
        /// The distal end (next joint, default target point) \[m\]; default the centre of mass.
        #[serde(default, deserialize_with = "super::exact::opt_array")]
        distal_end: Option<[f64; 3]>,
    },
}

/// One value per degree of freedom, or one value for a one-degree-of-freedom joint.
#[derive(Clone, Debug, Deserialize)]
#[serde(
    untagged,
    expecting = "expected one value (a number; for bounds a [lower, upper] pair) or a list of them, one per degree of freedom"
)]
pub enum PerDof<T> {
    /// A single value.
    One(T),
    /// One value per degree of freedom.
    Many(Vec<T>),
}

/// A joint.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Unique name.
    pub name: String,
    /// `revolute`, `universal`, `spherical` or `fixed`.
    #[serde(rename = "type")]
    pub kind: String,
    /// Parent body's name, or `base`.
    pub parent: String,
    /// Child body's name.
    pub child: String,
    /// Axis (revolute) or first axis (universal), in the parent's geometry frame.
    #[serde(default, deserialize_with = "super::exact::opt_array")]
    pub axis: Option<[f64; 3]>,
    /// Second axis of a universal joint, in the child's geometry frame.
    #[serde(default, deserialize_with = "super::exact::opt_array")]
    pub second_axis: Option<[f64; 3]>,
    /// Joint point on the parent \[m\] (default: the parent's distal end; the origin for the base).
    #[serde(default, deserialize_with = "super::exact::opt_array")]
    pub parent_point: Option<[f64; 3]>,
    /// Joint point on the child \[m\] (default: the child's geometry origin).
    #[serde(default, deserialize_with = "super::exact::opt_array")]
    pub child_point: Option<[f64; 3]>,
    /// Names of the joint's angles (default: the joint's name, or name_1, name_2, ...).
    pub dof_names: Option<Vec<String>>,
    /// Angle bounds \[deg\], \[lower, upper\] per degree of freedom (default unbounded).
    pub bounds_deg: Option<PerDof<[f64; 2]>>,
    /// Torque bounds \[N m\] per degree of freedom (default from \[controls\]).
    pub torque_bounds: Option<PerDof<[f64; 2]>>,
    /// Initial angle(s) \[deg\] (default 0).
    pub initial_deg: Option<PerDof<f64>>,
    /// Linear spring stiffness \[N m/rad\] (default 0).
    pub stiffness: Option<PerDof<f64>>,
    /// Linear damping \[N m s/rad\] (default 0).
    pub damping: Option<PerDof<f64>>,
    /// Spring rest angle(s) \[deg\] (default 0).
    pub rest_deg: Option<PerDof<f64>>,
}

/// The time grid.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// Final time T \[s\].
    pub duration: f64,
    /// Number N of intervals.
    pub intervals: usize,
    /// The per-step bound on every rotational joint coordinate \[deg\], or `"off"`.
    /// Default 30 deg (`ocp::DEFAULT_MAX_STEP_DEG`).
    #[serde(default)]
    pub max_step_deg: Option<StepBoundSpec>,
}

/// A per-step bound: a number of degrees, or `"off"`.
#[derive(Clone, Debug, Deserialize)]
#[serde(
    untagged,
    expecting = "expected a positive number of degrees or \"off\""
)]
pub enum StepBoundSpec {
    /// The bound \[deg\].
    Degrees(f64),
    /// `"off"`.
    Keyword(String),
}

/// A momentum condition: `"rest"` (zero), `"free"`, or the values \[N m s\].
#[derive(Clone, Debug, Deserialize)]
#[serde(
    untagged,
    expecting = "expected \"rest\", \"free\" or a list of numbers, one per degree of freedom"
)]
pub enum MomentumSpec {
    /// `rest` or `free`.
    Keyword(String),
    /// Given generalised momenta.
    Values(Vec<f64>),
}

/// Boundary conditions.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundarySpec {
    /// pi_0 (default rest).
    pub initial_momentum: Option<MomentumSpec>,
    /// pi_N (default rest).
    pub final_momentum: Option<MomentumSpec>,
    /// Whether u_0 is free within the bounds (default false).
    #[serde(default)]
    pub initial_free: bool,
}

/// The final condition: a body point at a position, or a configuration.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    /// Body carrying the point.
    pub body: Option<String>,
    /// The point in the body's geometry frame \[m\] (default: its distal end).
    #[serde(default, deserialize_with = "super::exact::opt_array")]
    pub point: Option<[f64; 3]>,
    /// Where the point must be at t_N \[m\].
    #[serde(default, deserialize_with = "super::exact::opt_array")]
    pub position: Option<[f64; 3]>,
    /// Or: the final joint angles \[deg\].
    pub configuration_deg: Option<Vec<f64>>,
    /// Or: the final orientation of `body`'s geometry frame, a rotation about this axis
    /// (world frame) ...
    #[serde(default, deserialize_with = "super::exact::opt_array")]
    pub rotation_axis: Option<[f64; 3]>,
    /// ... by this angle \[deg\].
    pub rotation_deg: Option<f64>,
}

/// Torque defaults.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlsSpec {
    /// Torque bounds \[N m\] for every joint without its own (default unbounded).
    #[serde(default, deserialize_with = "super::exact::opt_array")]
    pub torque_bounds: Option<[f64; 2]>,
}

/// One weighted term of a criterion.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TermSpec {
    /// Criterion name.
    pub name: String,
    /// Weight (default 1).
    pub weight: Option<f64>,
    /// Exponent p of a muscle criterion (default 2).
    #[serde(default)]
    pub exponent: Option<f64>,
    /// Per-muscle weights of a muscle criterion (default all 1).
    #[serde(default)]
    pub muscle_weights: Option<Vec<f64>>,
}

/// The criterion: one name or weighted terms.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CriterionSpec {
    /// A single criterion.
    pub name: Option<String>,
    /// Or a weighted sum.
    pub terms: Option<Vec<TermSpec>>,
    /// The body point of the Cartesian jerk criteria (default: the target's point).
    pub jerk_body: Option<String>,
    /// The point on `jerk_body` \[m\] (default: its distal end).
    #[serde(default, deserialize_with = "super::exact::opt_array")]
    pub jerk_point: Option<[f64; 3]>,
}

/// Solver settings.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// Ipopt's tol (default 1e-8).
    pub tol: Option<f64>,
    /// Ipopt's max_iter (default 3000).
    pub max_iter: Option<usize>,
    /// Ipopt's print_level (default 0).
    pub print_level: Option<i32>,
    /// `reduced` (joint angles, the default), `redundant` (director coordinates, body
    /// torques at spherical and free joints) or `multipliers` (director coordinates and
    /// constraint forces: linear in the number of bodies, for long chains).
    pub transcription: Option<String>,
    /// Number of starts of the multi-start (default 1).
    pub starts: Option<usize>,
    /// Seed of the random starts (default 1).
    pub seed: Option<u64>,
    /// Any further Ipopt option by name.
    #[serde(default)]
    pub options: BTreeMap<String, toml::Value>,
    /// Ipopt's linear solver: `"mumps"` (the default) or `"dmocc"` (dmocc's
    /// own KKT solver), or another of Ipopt's names.
    #[serde(default)]
    pub linear_solver: Option<String>,
}

/// A workspace constraint on a body point at every node: a half-space
/// (`normal . x >= offset`) or a box (`lower <= x <= upper`, componentwise).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathConstraintSpec {
    /// Body carrying the point.
    pub body: String,
    /// The point in the body's geometry frame \[m\] (default: its distal end).
    #[serde(default, deserialize_with = "super::exact::opt_array")]
    pub point: Option<[f64; 3]>,
    /// Half-space: its normal (pointing into the allowed side).
    #[serde(default, deserialize_with = "super::exact::opt_array")]
    pub normal: Option<[f64; 3]>,
    /// Half-space: normal . x >= offset \[m\] (normal a unit vector after normalisation).
    pub offset: Option<f64>,
    /// Box: lower corner \[m\] (-inf allowed).
    #[serde(default, deserialize_with = "super::exact::opt_array")]
    pub lower: Option<[f64; 3]>,
    /// Box: upper corner \[m\] (+inf allowed).
    #[serde(default, deserialize_with = "super::exact::opt_array")]
    pub upper: Option<[f64; 3]>,
}
