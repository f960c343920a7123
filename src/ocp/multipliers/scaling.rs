//! The scales of the multiplier transcription: the reduced transcription's factors
//! (reference torque and length, objective, dynamics and target factors), computed from
//! the start without building the reduced NLP.
use crate::mechanics::ReducedDynamics;
use crate::ocp::criteria::Context;
use crate::ocp::iterate::Iterate;
use crate::ocp::problem::OptimalControlProblem;
use crate::ocp::transcription::{reference_length, reference_torque, ScalingFactors};
use crate::ocp::variables::{GradientSink, Var};

/// The largest |dJ/dtau| tau_ref over the torques (the criteria read torques only).
struct Sensitivity {
    unit: f64,
    largest: f64,
    weight: f64,
}

impl GradientSink for Sensitivity {
    fn add(&mut self, var: Var, value: f64) {
        if let Var::Tau(..) = var {
            self.largest = self.largest.max((self.weight * value).abs() * self.unit);
        }
    }
}

/// The factors of [`ScalingFactors`] for `problem` from `start`, as the reduced
/// transcription defines them: tau_ref from the start's inverse dynamics, L from the
/// system's size, 1/max(|J|, max |dJ/dtau| tau_ref), 1/(dt tau_ref), 1/max(|target|, L/1000).
pub fn multiplier_scaling(
    problem: &OptimalControlProblem,
    dynamics: &ReducedDynamics,
    start: &Iterate,
) -> ScalingFactors {
    let length = reference_length(problem, start);
    let tau_ref = reference_torque(problem, dynamics, start, length);
    let ctx = Context {
        system: &problem.system,
        dynamics,
    };
    let f0 = problem.criterion.value(&ctx, start).abs();
    let mut sensitivity = Sensitivity {
        unit: tau_ref,
        largest: 0.0,
        weight: 1.0,
    };
    for (w, term) in &problem.criterion.terms {
        sensitivity.weight = *w;
        term.gradient(&ctx, start, &mut sensitivity);
    }
    let f_ref = f0.max(sensitivity.largest);
    let points = problem.target.points();
    let target = if points.is_empty() {
        1.0 / length
    } else {
        1.0 / points
            .iter()
            .map(|(_, x)| x.norm())
            .fold(1e-3 * length, f64::max)
    };
    ScalingFactors {
        objective: if f_ref.is_finite() && f_ref > 0.0 {
            1.0 / f_ref
        } else {
            1.0
        },
        dynamics: 1.0 / (problem.dt() * tau_ref),
        target,
        reference_torque: tau_ref,
        reference_length: length,
    }
}
