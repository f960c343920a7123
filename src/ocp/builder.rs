//! Building an optimal control problem in code, with the defaults of the scenario files:
//! start and end at rest, no bounds, no target until one is given.
use super::criteria::{criterion_by_name, Criterion, CRITERION_NAMES};
use super::problem::{InitialConfiguration, OptimalControlProblem, ProblemError, Target};
use crate::mechanics::{BodyPoint, MultibodySystem};
use nalgebra::Vector3;

/// Collects the data of an [`OptimalControlProblem`].
#[derive(Clone, Debug)]
pub struct ProblemBuilder {
    problem: OptimalControlProblem,
    criterion: Option<String>,
}

impl ProblemBuilder {
    /// A problem on `system` over `duration` \[s\] in `intervals` steps, from u = 0 at rest
    /// to rest, unbounded, minimum effort.
    pub fn new(system: MultibodySystem, duration: f64, intervals: usize) -> Self {
        let d = system.dofs();
        let inf = f64::INFINITY;
        ProblemBuilder {
            problem: OptimalControlProblem {
                system,
                duration,
                intervals,
                initial: InitialConfiguration {
                    u: vec![0.0; d],
                    free: false,
                },
                initial_momentum: Some(vec![0.0; d]),
                final_momentum: Some(vec![0.0; d]),
                target: Target::None,
                joint_bounds: vec![(-inf, inf); d],
                torque_bounds: vec![(-inf, inf); d],
                criterion: Criterion { terms: Vec::new() },
                path_constraints: Vec::new(),
                max_step: Some(super::problem::DEFAULT_MAX_STEP_DEG.to_radians()),
            },
            criterion: Some("min_effort".into()),
        }
    }

    /// The initial joint angles \[deg\].
    pub fn initial_deg(mut self, u: &[f64]) -> Self {
        self.problem.initial.u = u.iter().map(|v| v.to_radians()).collect();
        self
    }

    /// The final joint angles \[deg\] as the target.
    pub fn final_configuration_deg(mut self, u: &[f64]) -> Self {
        self.problem.target = Target::Configuration(u.iter().map(|v| v.to_radians()).collect());
        self
    }

    /// A body point (geometry frame of `body`) that must reach `position` \[m\] at t_N.
    pub fn final_point(mut self, body: usize, point: [f64; 3], position: [f64; 3]) -> Self {
        let point = BodyPoint::new(&self.problem.system, body, &Vector3::from(point));
        self.problem.target = Target::Point {
            point,
            position: Vector3::from(position),
        };
        self
    }

    /// Bounds of every joint angle \[deg\], one (lower, upper) per degree of freedom.
    pub fn joint_bounds_deg(mut self, bounds: &[(f64, f64)]) -> Self {
        self.problem.joint_bounds = bounds
            .iter()
            .map(|&(a, b)| (a.to_radians(), b.to_radians()))
            .collect();
        self
    }

    /// Bounds of every joint torque \[N m\], one (lower, upper) per degree of freedom.
    pub fn torque_bounds(mut self, bounds: &[(f64, f64)]) -> Self {
        self.problem.torque_bounds = bounds.to_vec();
        self
    }

    /// The criterion by name (`min_effort`, ...; the jerk criteria use the target point).
    pub fn criterion(mut self, name: &str) -> Self {
        self.criterion = Some(name.to_string());
        self
    }

    /// A weighted sum of criteria given directly.
    pub fn weighted_criterion(mut self, criterion: Criterion) -> Self {
        self.problem.criterion = criterion;
        self.criterion = None;
        self
    }

    /// Checks and returns the problem.
    pub fn build(mut self) -> Result<OptimalControlProblem, ProblemError> {
        if let Some(name) = &self.criterion {
            let point = match &self.problem.target {
                Target::Point { point, .. } => Some(point),
                _ => None,
            };
            let term = criterion_by_name(name, point).ok_or_else(|| {
                ProblemError::Invalid(format!("`{name}` is not a criterion here; use one of {CRITERION_NAMES:?} (the jerk criteria need a point target)"))
            })?;
            self.problem.criterion = Criterion::single(term);
        }
        self.problem.validate()?;
        Ok(self.problem)
    }
}
