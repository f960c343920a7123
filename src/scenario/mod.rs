//! Scenario files: a whole problem in one TOML file, validated with errors that name the
//! file, line, column, field and fix.
//!
//! # The format
//!
//! Every section maps onto the model ([`schema`] holds the fields, [`convert()`] every
//! check of physical and logical sense):
//!
//! | section | what | in code |
//! |---|---|---|
//! | `gravity` | g \[m/s^2\] (default (0, 0, -9.81)) | `SystemBuilder::new` |
//! | `[[bodies]]` | `name`, `shape` (cylinder, cone, box, sphere, given), `density` or `mass` | `SystemBuilder::body`, `body_with_inertia` |
//! | `[[joints]]` | `type` (revolute, universal, spherical, fixed, free), `parent`, `child`, `axis`, `second_axis`, `parent_point` (default the parent's distal end), `child_point`, `dof_names`, `bounds_deg`, `torque_bounds`, `initial_deg`, `stiffness`, `damping`, `rest_deg` | `SystemBuilder::revolute` ..., `joint_points`, `joint_spring`; `ProblemBuilder::joint_bounds_deg`, `torque_bounds`, `initial_deg` |
//! | `[controls]` | `torque_bounds` for every joint without its own | `ProblemBuilder::torque_bounds` |
//! | `[time]` | `duration` T \[s\], `intervals` N, `max_step_deg` (default 30, or "off") | `ProblemBuilder::new`, `max_step_deg` |
//! | `[boundary]` | `initial_momentum`, `final_momentum` ("rest", "free" or values), `initial_free` | `initial_momentum`, `final_momentum`, `initial_free` |
//! | `[target]`, `[[targets]]` | `body` and `position` (`point` default the distal end), `configuration_deg`, or `rotation_axis` and `rotation_deg` | `final_point`, `final_points`, `final_configuration_deg`, `final_orientation` |
//! | `[[path_constraints]]` | `body`, `point`, and `normal` + `offset` (a half-space) or `lower`/`upper` (a box) | `half_space`, `point_box` |
//! | `[criterion]` | `name`, or weighted `terms`; `jerk_body`, `jerk_point` | `criterion`, `criterion_terms`, `criterion_point` |
//! | `[solver]` | `transcription`, `tol`, `max_iter`, `print_level`, `starts`, `seed`, `linear_solver`, `[solver.options]` (any Ipopt option, checked by Ipopt) | `transcription`, `solve_options` |
//! | `[[muscles]]`, `[activation]`, `[reserves]` | the muscle-driven problem ([`muscles`]) | [`crate::ocp::muscle_driven::MuscleDrivenProblem`] |
//! | `[report]` | `label`, `plane`, `[[report.points]]`, `[report.spiral]`, `paper_table2` ([`report`]) | the report's options |
//!
//! (`SystemBuilder` is [`crate::mechanics::builder::SystemBuilder`], the others
//! [`crate::ocp::builder::ProblemBuilder`]'s methods: `tests/builder_scenarios.rs` builds
//! every shipped scenario in code and finds the same problem.) Angles are in degrees in
//! the files and radians in the model. [`overrides`] replaces values by their paths (the
//! command line's `--set time.intervals=100`), and [`input`] bounds what is read.
//!
//! # Reading a scenario
//!
//! [`load`] reads a file, [`parse`] a text; both return a [`Scenario`]: the
//! [`crate::ocp::OptimalControlProblem`], the solve options, the coordinate names, the
//! muscle-driven problem when there are muscles, and the report settings.
//!
//! ```
//! let text = r#"
//!     [[bodies]]
//!     name = "rod"
//!     shape = { type = "cylinder", length = 0.5, radius = 0.02 }
//!     mass = 1.0
//!     [[joints]]
//!     name = "hinge"
//!     type = "revolute"
//!     parent = "base"
//!     child = "rod"
//!     axis = [1.0, 0.0, 0.0]
//!     initial_deg = -90.0
//!     [time]
//!     duration = 1.0
//!     intervals = 20
//!     [target]
//!     configuration_deg = [0.0]
//!     [criterion]
//!     name = "min_torque_change"
//! "#;
//! let s = dmocc::scenario::parse(text, "rod.toml").unwrap();
//! assert_eq!(s.dof_names, ["hinge"]);
//! assert_eq!(s.problem.initial.u, [(-90f64).to_radians()]);
//! // A mistake is reported with the file, the field and the fix.
//! let err = dmocc::scenario::parse(&text.replace("0.5", "-0.5"), "rod.toml").unwrap_err();
//! let message = err.to_string();
//! assert!(message.contains("rod.toml") && message.contains("bodies[0].shape.length"), "{message}");
//! ```
pub mod convert;
pub mod error;
mod exact;
pub mod input;
pub mod limits;
pub mod muscles;
pub mod overrides;
pub mod probe;
pub mod report;
pub mod schema;

pub use convert::{convert, Scenario};
pub use error::ScenarioError;
pub use schema::ScenarioFile;

use std::path::Path;

/// Parses TOML text into a scenario; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<Scenario, ScenarioError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let spec: ScenarioFile =
        toml::from_str(text).map_err(|e| ScenarioError::from_toml(&e, text, file))?;
    convert(spec, file).map_err(|e| e.located(text))
}

/// Reads and converts a scenario file.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    let file = path.display().to_string();
    let text =
        input::read_text(path, input::SCENARIO_LIMIT).map_err(|source| ScenarioError::Io {
            file: file.clone(),
            source,
        })?;
    parse(&text, &file)
}

/// Parses TOML text with the values at the overrides' paths replaced (see [`overrides`]);
/// `file` names it in errors.
pub fn parse_with_overrides(
    text: &str,
    file: &str,
    overrides: &[overrides::Override],
) -> Result<Scenario, overrides::OverrideError> {
    let (text, _) = overrides::apply(text, file, overrides)?;
    parse(&text, file).map_err(overrides::OverrideError::Scenario)
}
