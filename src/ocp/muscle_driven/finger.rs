//! The canonical muscle-driven index finger (docs/muscle_finger.md): the canonical finger's
//! skeleton, boundary conditions and target, driven by its six muscles.
use super::problem::{MuscleDrivenProblem, MuscleQuantity, MuscleTerm};
use crate::actuation::finger::index_finger_muscles;
use crate::ocp::index_finger::index_finger_problem;

/// The muscle-driven finger with N intervals minimising the one muscle quantity (exponent
/// 2, weights 1): min_excitation or min_activation.
pub fn index_finger_muscle_problem(
    quantity: MuscleQuantity,
    intervals: usize,
) -> MuscleDrivenProblem {
    let mut base = index_finger_problem("min_effort", intervals).expect("a known criterion");
    base.criterion.terms.clear();
    MuscleDrivenProblem {
        base,
        muscles: index_finger_muscles(),
        muscle_terms: vec![MuscleTerm::new(quantity)],
        excitation_bounds: (0.01, 1.0),
        activation_bounds: (0.01, 1.0),
        reserves: None,
    }
}
