//! Per-step bounds on the rotation of every body.
//!
//! The rotation angle phi between two director frames R_a, R_b of one body satisfies
//! tr(R_a^T R_b) = 1 + 2 cos phi, and tr(R_a^T R_b) = sum_i d_i^a . d_i^b is bilinear in
//! the directors. So the bound phi <= Delta on every step of every body is the row
//!
//!   c_{n,b}(q_n, q_{n+1}) = sum_{i=1..3} d_i^b(q_n) . d_i^b(q_{n+1}) >= 1 + 2 cos Delta,
//!
//! n = 0..N-1, one for each body whose orientation can change. Its first derivatives are
//! dc/dq_n = S_b q_{n+1}, dc/dq_{n+1} = S_b q_n (S_b selects body b's nine director
//! coordinates), its only second derivative d^2 c / dq_n dq_{n+1} = S_b. On a spherical
//! or free joint the bounds on the rotation-vector components do not bound the rotation
//! of the body itself (a step of 42 deg with every component within 30 deg); this row
//! does, in both transcriptions. It cannot see full turns (tr = 3 after 360 deg), which
//! the per-coordinate bounds of revolute and universal angles exclude.
use crate::mechanics::{JointKind, MultibodySystem};
use std::ops::Range;

/// One body-rotation row: c_{node, body} >= 1 + 2 cos Delta.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RotationStepRow {
    /// The step from `node` to `node + 1`.
    pub node: usize,
    /// The body.
    pub body: usize,
    /// The constraint row.
    pub row: usize,
}

/// The lower bound 1 + 2 cos Delta of the trace for a largest step Delta \[rad\].
pub fn trace_lower_bound(max_step: f64) -> f64 {
    1.0 + 2.0 * max_step.cos()
}

/// The coordinates of body b's three directors in q.
pub fn directors(body: usize) -> Range<usize> {
    12 * body + 3..12 * body + 12
}

/// c = sum_i d_i^b(q_a) . d_i^b(q_b).
pub fn trace(qa: &[f64], qb: &[f64], body: usize) -> f64 {
    directors(body).map(|c| qa[c] * qb[c]).sum()
}

/// The bodies whose orientation depends on the joint coordinates (a joint with a rotation
/// on their path to the base), in index order.
pub fn rotating_bodies(system: &MultibodySystem) -> Vec<usize> {
    let joints = system.joints();
    (0..system.bodies().len())
        .filter(|&b| {
            let mut body = b;
            loop {
                let joint = &joints[system.joint_of_body(body)];
                if !matches!(joint.kind, JointKind::Fixed) {
                    return true;
                }
                match joint.parent {
                    Some(p) => body = p,
                    None => return false,
                }
            }
        })
        .collect()
}

/// The joint coordinates on which body b's orientation depends (the coordinates of the
/// joints on its path to the base), sorted.
pub fn ancestor_dofs(system: &MultibodySystem, body: usize) -> Vec<usize> {
    let joints = system.joints();
    let mut out = Vec::new();
    let mut b = body;
    loop {
        let j = system.joint_of_body(b);
        let first = system.dof_offset(j);
        out.extend(first..first + joints[j].kind.dofs());
        match joints[j].parent {
            Some(p) => b = p,
            None => break,
        }
    }
    out.sort_unstable();
    out
}

/// The rows for n = 0..N-1 and every rotating body, numbered from `first_row`.
pub fn rows(system: &MultibodySystem, intervals: usize, first_row: usize) -> Vec<RotationStepRow> {
    let bodies = rotating_bodies(system);
    let mut out = Vec::with_capacity(intervals * bodies.len());
    let mut row = first_row;
    for node in 0..intervals {
        for &body in &bodies {
            out.push(RotationStepRow { node, body, row });
            row += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Rotation3, Vector3};

    fn frame_q(r: &Matrix3<f64>) -> Vec<f64> {
        let mut q = vec![0.0; 12];
        q[3..12].copy_from_slice(r.as_slice());
        q
    }

    #[test]
    fn the_trace_gives_the_rotation_angle() {
        let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
        let base = Rotation3::from_euler_angles(0.4, -1.1, 2.0);
        for deg in [0.0, 10.0, 29.9, 30.0, 90.0, 179.0] {
            let phi = f64::to_radians(deg);
            let turned = base * Rotation3::new(axis * phi);
            let c = trace(&frame_q(base.matrix()), &frame_q(turned.matrix()), 0);
            assert!((c - (1.0 + 2.0 * phi.cos())).abs() < 1e-13, "{deg}: {c}");
            let allowed = c >= trace_lower_bound(30f64.to_radians()) - 1e-12;
            assert_eq!(allowed, deg <= 30.0, "{deg}");
        }
    }
}
