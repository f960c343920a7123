//! Size limits checked before any large allocation.
//!
//! The reduced transcription's DEL rows at node n couple every joint coordinate with every
//! coordinate on a common root path (its ancestors and descendants) at nodes n-1, n, n+1,
//! so its Jacobian has about
//!
//!   nnz ≈ 4 N c,   c = sum over coordinates i of (coordinates on the root path of i's joint
//!                      + coordinates below it),
//!
//! non-zeros: c = d^2 for a chain of d revolute joints (quadratic in its length), c ≈ d
//! for a shallow tree. The redundant transcription's P^T-premultiplied rows have the same
//! coupling. A scenario is refused when this estimate exceeds [`MAX_JACOBIAN_NONZEROS`]
//! (about 5 GB of Jacobian, Hessian and factorisation at ~100 bytes per non-zero), and
//! when it has more than [`MAX_BODIES`] bodies (the system keeps per-joint subtree lists).
use crate::mechanics::MultibodySystem;

/// Largest number of bodies of a scenario.
pub const MAX_BODIES: usize = 5_000;

/// Largest estimated number of non-zeros of the NLP's constraint Jacobian.
pub const MAX_JACOBIAN_NONZEROS: f64 = 5.0e7;

/// c of the module documentation: the number of coupled (row, coordinate) pairs per node.
/// O(number of joints).
pub fn coupled_pairs(system: &MultibodySystem) -> f64 {
    let joints = system.joints();
    let parent_joint = |j: usize| joints[j].parent.map(|b| system.joint_of_body(b));
    // Coordinates on the root path, the joint's own included (parents first).
    let mut above = vec![0.0f64; joints.len()];
    for &j in system.topological_order() {
        let own = joints[j].kind.dofs() as f64;
        above[j] = own + parent_joint(j).map_or(0.0, |p| above[p]);
    }
    // Coordinates strictly below (children last, so accumulate in reverse).
    let mut below = vec![0.0f64; joints.len()];
    for &j in system.topological_order().iter().rev() {
        if let Some(p) = parent_joint(j) {
            below[p] += below[j] + joints[j].kind.dofs() as f64;
        }
    }
    (0..joints.len())
        .map(|j| joints[j].kind.dofs() as f64 * (above[j] + below[j]))
        .sum()
}

/// The estimated number of Jacobian non-zeros at N intervals: 4 N c.
pub fn jacobian_estimate(system: &MultibodySystem, intervals: usize) -> f64 {
    4.0 * intervals as f64 * coupled_pairs(system)
}
