//! The torque transcription under the muscles: the reduced one (the joint angles u_n are
//! variables) or the redundant one (director coordinates q_n with g(q_n) = 0, the joint
//! angles read back from the directors, u_n = theta(q_n)).
//!
//! Either way the net joint torques tau_n stay variables of the transcription and enter its
//! dynamics rows as they do for a torque-driven problem (the reduced DEL, or the DEL
//! premultiplied by the director-built null space P(q_n)); the muscle rows tie them to
//! sum_m r_m F_m evaluated at u_n, which [`Skeleton::coordinates`] gives with their first
//! and second derivatives in the transcription's variables.
use crate::ipopt::Problem;
use crate::mechanics::JointKind;
use crate::ocp::iterate::Iterate;
use crate::ocp::problem::{OptimalControlProblem, ProblemError};
use crate::ocp::redundant::{AngleMap, RedundantTranscription};
use crate::ocp::solve::TranscriptionKind;
use crate::ocp::transcription::Transcription;
use crate::ocp::variables::Var;

/// The transcription of the skeleton's torque problem.
// One of each lives per solve; boxing the larger one buys nothing.
#[allow(clippy::large_enum_variant)]
pub enum Skeleton {
    /// Joint angles as variables.
    Reduced(Transcription),
    /// Director coordinates as variables.
    Redundant(RedundantTranscription),
}

/// Why a muscle-driven problem cannot use the redundant transcription, if it cannot: the
/// muscle paths are functions of joint angles, which the directors give back only for
/// revolute joints and only in (-pi, pi].
pub fn redundant_refusal(base: &OptimalControlProblem) -> Option<String> {
    let system = &base.system;
    for (j, joint) in system.joints().iter().enumerate() {
        if !matches!(joint.kind, JointKind::Revolute { .. }) {
            return Some(format!(
                "the redundant transcription of a muscle-driven problem needs revolute joints only (the muscle paths are functions of the joint angles, read back from the directors): joint `{}` is not revolute",
                joint.name
            ));
        }
        let (lo, hi) = base.joint_bounds[system.dof_offset(j)];
        let pi = std::f64::consts::PI;
        if !(lo > -pi && hi < pi) {
            return Some(format!(
                "the redundant transcription of a muscle-driven problem reads the joint angles back from the directors in (-pi, pi]: joint `{}` has bounds [{lo}, {hi}] rad; give bounds inside (-pi, pi)",
                joint.name
            ));
        }
    }
    None
}

impl Skeleton {
    /// Transcribes the skeleton's problem (torque bounds already lifted) from `start`.
    pub fn new(
        kind: TranscriptionKind,
        base: OptimalControlProblem,
        start: &Iterate,
    ) -> Result<Self, ProblemError> {
        match kind {
            TranscriptionKind::Reduced => Ok(Skeleton::Reduced(Transcription::new(base, start)?)),
            TranscriptionKind::Redundant => {
                if let Some(why) = redundant_refusal(&base) {
                    return Err(ProblemError::Invalid(why));
                }
                Ok(Skeleton::Redundant(RedundantTranscription::new(
                    base, start,
                )?))
            }
            TranscriptionKind::Multipliers => Err(ProblemError::Invalid(
                "the multiplier transcription takes torque-driven problems only: use transcription = \"reduced\" or \"redundant\" with muscles".into(),
            )),
        }
    }

    /// Which transcription this is.
    pub fn kind(&self) -> TranscriptionKind {
        match self {
            Skeleton::Reduced(_) => TranscriptionKind::Reduced,
            Skeleton::Redundant(_) => TranscriptionKind::Redundant,
        }
    }

    /// The transcription as an NLP.
    pub fn nlp(&self) -> &dyn Problem {
        match self {
            Skeleton::Reduced(t) => t,
            Skeleton::Redundant(t) => t,
        }
    }

    /// The transcription as an NLP (evaluations).
    pub fn nlp_mut(&mut self) -> &mut dyn Problem {
        match self {
            Skeleton::Reduced(t) => t,
            Skeleton::Redundant(t) => t,
        }
    }

    /// Turns the reduced transcription's automatic scaling off (the redundant one's
    /// scaling only enters through [`super::MuscleDrivenNlp`]'s, which is off then too).
    pub fn without_scaling(self) -> Self {
        match self {
            Skeleton::Reduced(t) => Skeleton::Reduced(t.without_scaling()),
            s => s,
        }
    }

    /// The transcription's variables of a trajectory.
    pub fn to_x(&self, it: &Iterate) -> Vec<f64> {
        match self {
            Skeleton::Reduced(t) => {
                let mut x = vec![0.0; t.layout().len()];
                it.to_x(t.layout(), &mut x);
                x
            }
            Skeleton::Redundant(t) => t.to_x(it),
        }
    }

    /// The NLP index of tau_{n,i}.
    pub fn tau_index(&self, n: usize, i: usize) -> usize {
        match self {
            Skeleton::Reduced(t) => t
                .layout()
                .index(Var::Tau(n, i))
                .expect("torques are variables"),
            Skeleton::Redundant(t) => t.torque_variable(n, i),
        }
    }

    /// The first torque variable (those before it are coordinates).
    pub fn first_torque_variable(&self) -> usize {
        match self {
            Skeleton::Reduced(t) => t.layout().u_count(),
            Skeleton::Redundant(t) => t.first_torque_variable(),
        }
    }

    /// The reference torque of the scaling \[N m\].
    pub fn reference_torque(&self) -> f64 {
        match self {
            Skeleton::Reduced(t) => t.scaling_factors().reference_torque,
            Skeleton::Redundant(t) => t.reference_torque(),
        }
    }

    /// The joint coordinates u_{n,i} (i = 0..d) at node n as functions of the variables:
    /// u_{n,i} itself (gradient 1, or none when u_0 is fixed) for the reduced
    /// transcription, theta_i(q_n) for the redundant one (with its Hessian when `second`).
    pub fn coordinates(&self, x: &[f64], n: usize, second: bool) -> Vec<AngleMap> {
        match self {
            Skeleton::Reduced(t) => {
                let p = t.problem();
                (0..p.dofs())
                    .map(|i| match t.layout().index(Var::U(n, i)) {
                        Some(j) => AngleMap {
                            value: x[j],
                            gradient: vec![(j, 1.0)],
                            hessian: Vec::new(),
                        },
                        None => AngleMap {
                            value: p.initial.u[i],
                            ..AngleMap::default()
                        },
                    })
                    .collect()
            }
            Skeleton::Redundant(t) => {
                let system = &t.problem().system;
                let maps = t.joint_angle_maps(x, n, second);
                let mut out = vec![AngleMap::default(); system.dofs()];
                for (j, m) in maps.into_iter().enumerate() {
                    out[system.dof_offset(j)] = m;
                }
                out
            }
        }
    }

    /// Whether the coordinates have curvature in the variables (the redundant
    /// transcription's theta(q)).
    pub fn curved(&self) -> bool {
        matches!(self, Skeleton::Redundant(_))
    }

    /// The trajectory in joint angles (read back from the directors for the redundant
    /// transcription) and torques at x.
    pub fn iterate(&self, x: &[f64]) -> Iterate {
        match self {
            Skeleton::Reduced(t) => t.iterate(x),
            Skeleton::Redundant(t) => Iterate::new(t.problem(), t.joint_angles(x), t.torques(x)),
        }
    }

    /// The skeleton's criterion (torque and kinematic terms) at x.
    pub fn criterion_value(&self, x: &[f64]) -> f64 {
        match self {
            Skeleton::Reduced(t) => t.problem().criterion.value(&t.context(), &t.iterate(x)),
            Skeleton::Redundant(t) => t.criterion_value(x),
        }
    }

    /// The transcription's row groups (first row, count, kind), in row order.
    pub fn row_groups(&self) -> Vec<(usize, usize, &'static str)> {
        match self {
            Skeleton::Reduced(t) => t.row_groups(),
            Skeleton::Redundant(t) => t.row_groups(),
        }
    }

    /// The largest unscaled residual of each equality row group at x (path constraints and
    /// joint-angle bounds left out), in the transcription's own rows.
    pub fn residual_groups(&self, x: &[f64]) -> Vec<(String, f64)> {
        let (g, groups) = match self {
            Skeleton::Reduced(t) => (t.constraint_residuals(&t.iterate(x)), t.row_groups()),
            Skeleton::Redundant(t) => (t.constraint_rows(x), t.row_groups()),
        };
        let mut out: Vec<(String, f64)> = Vec::new();
        for (first, count, kind) in groups {
            // Inequality rows (workspace, per-step bounds, angle bounds) are not residuals.
            if matches!(
                kind,
                "path" | "step" | "rotation_step" | "custom" | "angle" | "target_bound"
            ) {
                continue;
            }
            let worst = g[first..first + count]
                .iter()
                .fold(0.0f64, |a, v| a.max(v.abs()));
            match out.iter_mut().find(|(k, _)| k == kind) {
                Some((_, w)) => *w = w.max(worst),
                None => out.push((kind.to_string(), worst)),
            }
        }
        out
    }
}
