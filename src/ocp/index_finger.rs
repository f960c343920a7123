//! The canonical index-finger problem of `docs/index_finger.md` in code
//! (the scenario files under `scenarios/index_finger/` describe the same problem).
use super::criteria::{criterion_by_name, Criterion};
use super::problem::{InitialConfiguration, OptimalControlProblem, Target};
use crate::mechanics::models::{fingertip, index_finger};
use crate::mechanics::BodyPoint;
use nalgebra::Vector3;

/// Final fingertip location \[m\] (docs/index_finger.md section 3).
pub const FINGER_TARGET: [f64; 3] = [0.0, 0.049, 0.04];
/// Joint-angle bounds \[deg\]: MCP -45..45, PIP 0..100, DIP 0..70.
pub const FINGER_JOINT_BOUNDS_DEG: [(f64, f64); 3] = [(-45.0, 45.0), (0.0, 100.0), (0.0, 70.0)];
/// Torque bound \[N m\] (this project's choice).
pub const FINGER_TORQUE_BOUND: f64 = 1.0;

/// The fingertip as a body point of the finger.
pub fn finger_tip_point() -> BodyPoint {
    let system = index_finger();
    let (k, tip) = fingertip();
    BodyPoint::new(&system, k, &tip)
}

/// The canonical problem for `criterion` with N intervals on \[0, 1 s\].
pub fn index_finger_problem(criterion: &str, intervals: usize) -> Option<OptimalControlProblem> {
    let system = index_finger();
    let tip = finger_tip_point();
    let term = criterion_by_name(criterion, Some(&tip))?;
    Some(OptimalControlProblem {
        system,
        duration: 1.0,
        intervals,
        initial: InitialConfiguration {
            u: vec![0.0; 3],
            free: false,
        },
        initial_momentum: Some(vec![0.0; 3]),
        final_momentum: Some(vec![0.0; 3]),
        target: Target::Point {
            point: tip,
            position: Vector3::from(FINGER_TARGET),
        },
        joint_bounds: FINGER_JOINT_BOUNDS_DEG
            .iter()
            .map(|&(lo, hi)| (lo.to_radians(), hi.to_radians()))
            .collect(),
        torque_bounds: vec![(-FINGER_TORQUE_BOUND, FINGER_TORQUE_BOUND); 3],
        criterion: Criterion::single(term),
        path_constraints: Vec::new(),
        // The spec's discrete problem has no per-step bound.
        max_step: None,
        custom_constraints: Vec::new(),
    })
}
