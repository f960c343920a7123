//! Joint torques as forces on the directors, f = B(q)^T c.
//!
//! The null space matrix's column of joint coordinate i turns the joint's subtree about the
//! world axis w_i(q): parent-fixed for revolute joints and first universal axes,
//! child-fixed for second universal axes ([`MultibodySystem::null_space`]). The torque c_i
//! about w_i, acting on the child and reacting on the parent, is in director coordinates
//!
//!   f_{b, d_I} = sigma_b / 2 c_i w_i x d^b_I  (I = 1, 2, 3),   f_{b, phi} = 0,
//!
//! with sigma = +1 on the child and -1 on the parent. Its virtual work under the column of
//! coordinate j is, for every body that both turn, sum_I (w_j x d_I) . (1/2 c_i w_i x d_I)
//! = c_i w_j . w_i (orthonormal directors); the couples of joints inside a subtree cancel,
//! so P(q)^T B(q)^T c = c on the constraint manifold (orthogonal universal axes). The
//! reduced DEL's dt/2 (tau_{n-1} + tau_n) is thus B(q_n)^T dt/2 (tau_{n-1} + tau_n) here.
//! w_i = sum_J a_J e_J is linear in the directors e_J of its owner body (constant on the
//! base), so f is trilinear in c, the owner's and the body's directors, and the
//! derivatives below are exact.
use crate::mechanics::{JointKind, MultibodySystem};
use nalgebra::Vector3;

const BODY: usize = crate::mechanics::body::BODY_COORDINATES;

/// One joint coordinate's torque axis.
#[derive(Clone, Debug)]
pub struct TorqueAxis {
    /// The joint coordinate.
    pub dof: usize,
    /// (body, sigma): the child (+1) and the parent (-1), if not the base.
    pub bodies: Vec<(usize, f64)>,
    /// The body whose directors carry the axis (None: a constant world axis).
    pub owner: Option<usize>,
    /// The axis's director coordinates a in its owner (the world vector for the base).
    pub a: Vector3<f64>,
}

/// The torque axes of every joint coordinate.
#[derive(Clone, Debug)]
pub struct JointTorques {
    /// One axis per joint coordinate, in coordinate order.
    pub axes: Vec<TorqueAxis>,
}

/// The three components of director I of body b in q.
fn director(q: &[f64], b: usize, i: usize) -> Vector3<f64> {
    let o = BODY * b + 3 * i;
    Vector3::new(q[o], q[o + 1], q[o + 2])
}

/// [v]x, the matrix of w -> v x w.
fn cross(v: &Vector3<f64>) -> [[f64; 3]; 3] {
    [[0.0, -v.z, v.y], [v.z, 0.0, -v.x], [-v.y, v.x, 0.0]]
}

/// Emits scale m\[k\]\[l\] at (row + k, col + l) for k != l (a cross matrix's diagonal is
/// zero).
fn emit_cross(
    m: &[[f64; 3]; 3],
    scale: f64,
    row: usize,
    col: usize,
    emit: &mut dyn FnMut(usize, usize, f64),
) {
    for (k, mk) in m.iter().enumerate() {
        for (l, v) in mk.iter().enumerate() {
            if k != l {
                emit(row + k, col + l, scale * v);
            }
        }
    }
}

impl JointTorques {
    /// The axes of a tree of revolute, universal and fixed joints; the joint that is not
    /// one of those otherwise.
    pub fn new(system: &MultibodySystem) -> Result<Self, String> {
        let mut axes = Vec::new();
        for (j, joint) in system.joints().iter().enumerate() {
            let off = system.dof_offset(j);
            let mut bodies = vec![(joint.child, 1.0)];
            bodies.extend(joint.parent.map(|p| (p, -1.0)));
            let in_parent = |a: &Vector3<f64>| match joint.parent {
                None => (None, *a),
                Some(p) => (Some(p), system.bodies()[p].director_direction(a)),
            };
            let owned: Vec<(Option<usize>, Vector3<f64>)> = match &joint.kind {
                JointKind::Revolute { axis } => vec![in_parent(axis)],
                JointKind::Universal { first, second } => vec![
                    in_parent(first),
                    (
                        Some(joint.child),
                        system.bodies()[joint.child].director_direction(second),
                    ),
                ],
                JointKind::Fixed => vec![],
                JointKind::Spherical | JointKind::Free => return Err(joint.name.clone()),
            };
            for (k, (owner, a)) in owned.into_iter().enumerate() {
                axes.push(TorqueAxis {
                    dof: off + k,
                    bodies: bodies.clone(),
                    owner,
                    a,
                });
            }
        }
        Ok(JointTorques { axes })
    }

    /// The world axis w = sum_J a_J e_J.
    fn axis(&self, ax: &TorqueAxis, q: &[f64]) -> Vector3<f64> {
        match ax.owner {
            None => ax.a,
            Some(s) => (0..3).map(|j| director(q, s, j + 1) * ax.a[j]).sum(),
        }
    }

    /// out += B(q)^T c.
    pub fn add_forces(&self, q: &[f64], c: &[f64], out: &mut [f64]) {
        for ax in &self.axes {
            let w = self.axis(ax, q) * c[ax.dof];
            for &(b, sigma) in &ax.bodies {
                for i in 1..4 {
                    let f = w.cross(&director(q, b, i)) * (0.5 * sigma);
                    for k in 0..3 {
                        out[BODY * b + 3 * i + k] += f[k];
                    }
                }
            }
        }
    }

    /// The first derivatives of B(q)^T c: `dq(row, coordinate, value)` and
    /// `dc(row, joint coordinate, value)` (rows and coordinates of q), structural
    /// non-zeros in a fixed order; an entry may repeat (the values add up).
    pub fn jacobian(
        &self,
        q: &[f64],
        c: &[f64],
        dq: &mut dyn FnMut(usize, usize, f64),
        dc: &mut dyn FnMut(usize, usize, f64),
    ) {
        for ax in &self.axes {
            let w = self.axis(ax, q);
            let cw = cross(&w);
            for &(b, sigma) in &ax.bodies {
                let h = 0.5 * sigma;
                for i in 1..4 {
                    let d = director(q, b, i);
                    let row = BODY * b + 3 * i;
                    let wd = w.cross(&d);
                    for k in 0..3 {
                        dc(row + k, ax.dof, h * wd[k]);
                    }
                    // d f / d d_I = h c [w]x.
                    emit_cross(&cw, h * c[ax.dof], row, row, dq);
                    // d f / d e_J = - h c a_J [d_I]x.
                    if let Some(s) = ax.owner {
                        let cd = cross(&d);
                        for (j, &a) in ax.a.iter().enumerate().filter(|(_, a)| **a != 0.0) {
                            let s_row = BODY * s + 3 * (j + 1);
                            emit_cross(&cd, -h * c[ax.dof] * a, row, s_row, dq);
                        }
                    }
                }
            }
        }
    }

    /// The second derivatives of y . B(q)^T c (y: multipliers of the q rows), as mixed
    /// partials between distinct symbols: `qq(a, b, v)` for coordinates, `cq(dof, a, v)`
    /// for a joint coordinate's torque and a coordinate. Each entry is d^2/dx_a dx_b for
    /// two different symbols (a coordinate may appear as both, when the axis's owner is the
    /// body itself: the caller adds both orders).
    pub fn hessian(
        &self,
        q: &[f64],
        c: &[f64],
        y: &[f64],
        qq: &mut dyn FnMut(usize, usize, f64),
        cq: &mut dyn FnMut(usize, usize, f64),
    ) {
        for ax in &self.axes {
            let w = self.axis(ax, q);
            for &(b, sigma) in &ax.bodies {
                let h = 0.5 * sigma;
                let mut dy = Vector3::zeros();
                for i in 1..4 {
                    let row = BODY * b + 3 * i;
                    let yi = Vector3::new(y[row], y[row + 1], y[row + 2]);
                    let d = director(q, b, i);
                    dy += d.cross(&yi);
                    // d^2 / dc d d_I = h (y_I x w).
                    let yw = yi.cross(&w);
                    for k in 0..3 {
                        cq(ax.dof, row + k, h * yw[k]);
                    }
                    // d^2 / d d_I[k] d e_J[l] = h c a_J [y_I]x[k][l].
                    if let Some(s) = ax.owner {
                        let cy = cross(&yi);
                        for (j, &a) in ax.a.iter().enumerate().filter(|(_, a)| **a != 0.0) {
                            let s_row = BODY * s + 3 * (j + 1);
                            emit_cross(&cy, h * c[ax.dof] * a, row, s_row, qq);
                        }
                    }
                }
                // d^2 / dc d e_J = h a_J sum_I d_I x y_I.
                if let Some(s) = ax.owner {
                    for (j, &a) in ax.a.iter().enumerate().filter(|(_, a)| **a != 0.0) {
                        let s_row = BODY * s + 3 * (j + 1);
                        for (k, v) in dy.iter().enumerate() {
                            cq(ax.dof, s_row + k, h * a * v);
                        }
                    }
                }
            }
        }
    }
}
