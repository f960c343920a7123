//! Building an optimal control problem in code, with the defaults of the scenario files:
//! start and end at rest, no bounds, no target until one is given, the per-step bound of
//! [`super::problem::DEFAULT_MAX_STEP_DEG`], the reduced transcription.
//!
//! Every section of a scenario file has its method: `[[joints]]` angles and bounds
//! ([`ProblemBuilder::initial_deg`], [`ProblemBuilder::joint_bounds_deg`],
//! [`ProblemBuilder::torque_bounds`]), `[time] max_step_deg`
//! ([`ProblemBuilder::max_step_deg`]), `[boundary]` ([`ProblemBuilder::initial_momentum`],
//! [`ProblemBuilder::final_momentum`], [`ProblemBuilder::initial_free`]), `[target]` and
//! `[[targets]]` ([`ProblemBuilder::final_point`], [`ProblemBuilder::final_points`],
//! [`ProblemBuilder::final_configuration_deg`], [`ProblemBuilder::final_orientation`]),
//! `[criterion]` ([`ProblemBuilder::criterion`], [`ProblemBuilder::criterion_terms`],
//! [`ProblemBuilder::criterion_point`]), `[[path_constraints]]`
//! ([`ProblemBuilder::half_space`], [`ProblemBuilder::point_box`]) and `[solver]`
//! ([`ProblemBuilder::transcription`], [`ProblemBuilder::solve_options`], returned by
//! [`ProblemBuilder::build_with_options`]). Joint springs and dampers belong to the system:
//! [`crate::mechanics::builder::SystemBuilder::joint_spring`].
use super::criteria::{criterion_by_name, Criterion, CRITERION_NAMES};
use super::problem::{
    InitialConfiguration, OptimalControlProblem, PathConstraint, ProblemError, Target,
};
use super::solve::{SolveOptions, TranscriptionKind};
use crate::mechanics::builder::BodyRef;
use crate::mechanics::{BodyPoint, MultibodySystem};
use nalgebra::Vector3;

/// Collects the data of an [`OptimalControlProblem`].
#[derive(Clone, Debug)]
pub struct ProblemBuilder {
    problem: OptimalControlProblem,
    criterion: Option<String>,
    /// Weighted criterion terms by name (`[criterion] terms`), instead of `criterion`.
    terms: Option<Vec<(f64, String)>>,
    /// The body point of the Cartesian criteria (`criterion.jerk_body`; default the first
    /// target point).
    criterion_point: Option<BodyPoint>,
    options: SolveOptions,
    error: Option<String>,
    /// User-defined cost terms added to the criterion by `build` ([`ProblemBuilder::custom_cost`]).
    custom_costs: Vec<(f64, std::sync::Arc<dyn super::criteria::CostTerm>)>,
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
                custom_constraints: Vec::new(),
            },
            criterion: Some("min_effort".into()),
            terms: None,
            criterion_point: None,
            options: SolveOptions::default(),
            error: None,
            custom_costs: Vec::new(),
        }
    }

    /// The per-step bound Delta \[deg\] on every rotational joint coordinate (`[time]
    /// max_step_deg`; see [`OptimalControlProblem::max_step`]); None switches it off
    /// (`max_step_deg = "off"`).
    pub fn max_step_deg(mut self, delta: Option<f64>) -> Self {
        self.problem.max_step = delta.map(f64::to_radians);
        self
    }

    /// The transcription (`[solver] transcription`): reduced (joint angles, the default) or
    /// redundant (director coordinates). It goes into the [`SolveOptions`] of
    /// [`ProblemBuilder::build_with_options`]; `build` checks that the transcription can
    /// take the problem.
    pub fn transcription(mut self, kind: TranscriptionKind) -> Self {
        self.options.transcription = kind;
        self
    }

    /// The solver settings, starts and seed (`[solver]`); the transcription given by
    /// [`ProblemBuilder::transcription`] is kept when called after it, replaced when
    /// called before.
    pub fn solve_options(mut self, options: SolveOptions) -> Self {
        self.options = options;
        self
    }

    /// A weighted sum of named criteria (`[criterion] terms`): J = sum_i w_i J_i, with
    /// w_i >= 0 and finite, not all zero.
    pub fn criterion_terms(mut self, terms: &[(f64, &str)]) -> Self {
        self.terms = Some(terms.iter().map(|(w, n)| (*w, n.to_string())).collect());
        self.criterion = None;
        self
    }

    /// The body point of the Cartesian criteria (min_jerk, min_jerk_interior;
    /// `criterion.jerk_body` and `criterion.jerk_point`); default the first target point.
    pub fn criterion_point(mut self, body: impl BodyRef, point: [f64; 3]) -> Self {
        match self.point(&body, point) {
            Some(p) => self.criterion_point = Some(p),
            None => {
                self.error = Some("criterion_point: names the base, which does not move".into())
            }
        }
        self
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

    /// A body point (geometry frame of `body`, a [`crate::mechanics::builder::BodyId`] or an
    /// index) that must reach `position` \[m\] at t_N. The base names no body: the
    /// problem's `build` then fails.
    pub fn final_point(mut self, body: impl BodyRef, point: [f64; 3], position: [f64; 3]) -> Self {
        match self.point(&body, point) {
            Some(point) => {
                self.problem.target = Target::Point {
                    point,
                    position: Vector3::from(position),
                }
            }
            None => self.error = Some("final_point: names the base, which does not move".into()),
        }
        self
    }

    /// Several body points at once (`[[targets]]`): (body, point, position) each.
    pub fn final_points<B: BodyRef>(mut self, targets: &[(B, [f64; 3], [f64; 3])]) -> Self {
        let mut list = Vec::new();
        for (body, point, position) in targets {
            match self.point(body, *point) {
                Some(p) => list.push((p, Vector3::from(*position))),
                None => {
                    self.error = Some("final_points: names the base, which does not move".into())
                }
            }
        }
        self.problem.target = Target::Points(list);
        self
    }

    /// The final orientation of `body`'s geometry frame: a rotation by `angle_deg` about
    /// `axis` (world frame) from the reference orientation.
    pub fn final_orientation(mut self, body: impl BodyRef, axis: [f64; 3], angle_deg: f64) -> Self {
        let axis = Vector3::from(axis);
        match body.body_index() {
            Some(k) if axis.norm() > 0.0 => {
                let rotation = crate::mechanics::kinematics::axis_rotation::<f64>(
                    &axis.normalize(),
                    angle_deg.to_radians(),
                );
                self.problem.target = Target::Orientation { body: k, rotation };
            }
            _ => self.error = Some("final_orientation: needs a body and a non-zero axis".into()),
        }
        self
    }

    /// u_0 free within the joint bounds (the initial angles are then the start value).
    pub fn initial_free(mut self) -> Self {
        self.problem.initial.free = true;
        self
    }

    /// The initial momentum pi_0 \[N m s\]: Some(values), or None for free.
    pub fn initial_momentum(mut self, pi: Option<Vec<f64>>) -> Self {
        self.problem.initial_momentum = pi;
        self
    }

    /// The final momentum pi_N \[N m s\]: Some(values), or None for free.
    pub fn final_momentum(mut self, pi: Option<Vec<f64>>) -> Self {
        self.problem.final_momentum = pi;
        self
    }

    /// A workspace half-space at every node: normal . x >= offset for the body point
    /// (`[[path_constraints]]` with `normal` and `offset`).
    pub fn half_space(
        mut self,
        body: impl BodyRef,
        point: [f64; 3],
        normal: [f64; 3],
        offset: f64,
    ) -> Self {
        let n = Vector3::from(normal);
        let norm = n.norm();
        match self.point(&body, point) {
            Some(point) if norm > 0.0 => self.problem.path_constraints.push(PathConstraint {
                point,
                direction: n / norm,
                lower: offset / norm,
                upper: f64::INFINITY,
            }),
            _ => self.error = Some("half_space: needs a body and a non-zero normal".into()),
        }
        self
    }

    /// A workspace box at every node: lower <= x <= upper componentwise (infinite sides
    /// allowed), as `[[path_constraints]]` with `lower` and `upper`.
    pub fn point_box(
        mut self,
        body: impl BodyRef,
        point: [f64; 3],
        lower: [f64; 3],
        upper: [f64; 3],
    ) -> Self {
        let Some(p) = self.point(&body, point) else {
            self.error = Some("point_box: names the base, which does not move".into());
            return self;
        };
        for a in 0..3 {
            if lower[a].is_finite() || upper[a].is_finite() {
                let mut e = Vector3::zeros();
                e[a] = 1.0;
                self.problem.path_constraints.push(PathConstraint {
                    point: p.clone(),
                    direction: e,
                    lower: lower[a],
                    upper: upper[a],
                });
            }
        }
        self
    }

    fn point(&self, body: &impl BodyRef, point: [f64; 3]) -> Option<BodyPoint> {
        let k = body.body_index()?;
        (k < self.problem.system.bodies().len())
            .then(|| BodyPoint::new(&self.problem.system, k, &Vector3::from(point)))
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

    /// Checks and returns the problem (with the reduced transcription unless
    /// [`ProblemBuilder::transcription`] chose another, which is then checked to take the
    /// problem; its choice is returned by [`ProblemBuilder::build_with_options`]).
    pub fn build(self) -> Result<OptimalControlProblem, ProblemError> {
        self.build_with_options().map(|(problem, _)| problem)
    }

    /// Checks and returns the problem and the options to solve it with (the
    /// transcription, settings, starts and seed given to the builder):
    /// `let (problem, options) = builder.build_with_options()?; problem.solve(&options)`.
    pub fn build_with_options(
        mut self,
    ) -> Result<(OptimalControlProblem, SolveOptions), ProblemError> {
        if let Some(e) = self.error.take() {
            return Err(ProblemError::Invalid(e));
        }
        let point = self
            .criterion_point
            .as_ref()
            .or(self.problem.target.first_point());
        let term = |name: &str| {
            criterion_by_name(name, point).ok_or_else(|| {
                ProblemError::Invalid(format!("`{name}` is not a criterion here; use one of {CRITERION_NAMES:?} (the jerk criteria need a point target or a criterion point)"))
            })
        };
        if let Some(name) = &self.criterion {
            self.problem.criterion = Criterion::single(term(name)?);
        } else if let Some(terms) = &self.terms {
            let mut list = Vec::new();
            for (w, name) in terms {
                if !(w.is_finite() && *w >= 0.0) {
                    return Err(ProblemError::Invalid(format!(
                        "criterion term `{name}`: the weight must be finite and >= 0, got {w}"
                    )));
                }
                list.push((*w, term(name)?));
            }
            if list.iter().all(|(w, _)| *w == 0.0) {
                return Err(ProblemError::Invalid(
                    "every criterion weight is zero, so there is nothing to minimise".into(),
                ));
            }
            self.problem.criterion = Criterion { terms: list };
        }
        let custom = std::mem::take(&mut self.custom_costs);
        self.problem.criterion.terms.extend(custom);
        self.problem.validate()?;
        if self.options.transcription == TranscriptionKind::Redundant {
            let start = super::initial_guess::default_guess(&self.problem);
            super::redundant::RedundantTranscription::new(self.problem.clone(), &start)?;
        }
        if self.options.transcription == TranscriptionKind::Multipliers {
            if let Some(why) = super::multipliers::refusal(&self.problem) {
                return Err(ProblemError::Invalid(why));
            }
        }
        Ok((self.problem, self.options))
    }
}

impl OptimalControlProblem {
    /// Solves the problem without a progress closure (one start from the default guess
    /// with `options`, the reduced or redundant transcription as `options` says):
    /// `problem.solve(&SolveOptions::default())`.
    pub fn solve(
        &self,
        options: &super::solve::SolveOptions,
    ) -> Result<super::solve::OcpSolution, super::solve::SolveError> {
        super::solve::solve(self, None, options, &mut |_, _| true)
    }
}

impl ProblemBuilder {
    /// Adds `weight` J to the criterion, J a user-defined cost term with derivatives by
    /// automatic differentiation ([`crate::ocp::custom`]): the criterion becomes the named
    /// one (min_effort unless [`ProblemBuilder::criterion`] says otherwise) plus the custom
    /// terms. For custom terms alone, give `weighted_criterion(Criterion { terms: vec![] })`
    /// first.
    pub fn custom_cost(mut self, weight: f64, term: super::custom::CustomCost) -> Self {
        if !weight.is_finite() {
            self.error = Some(format!(
                "custom_cost: the weight of `{}` is {weight}, it must be finite",
                super::criteria::CostTerm::name(&term)
            ));
        }
        self.custom_costs.push((weight, std::sync::Arc::new(term)));
        self
    }

    /// Adds a user-defined constraint lower <= g <= upper (at every node or at one time)
    /// with derivatives by automatic differentiation ([`crate::ocp::custom`]).
    pub fn custom_constraint(mut self, constraint: super::custom::CustomConstraint) -> Self {
        self.problem.custom_constraints.push(constraint);
        self
    }
}
