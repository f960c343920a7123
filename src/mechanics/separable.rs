//! Exact derivatives of q = F(u) in plain f64 for systems whose joints are revolute,
//! universal or fixed (no spherical joint): the earlier fast path, kept as a test reference
//! for `mechanics::tree_derivatives`.
//!
//! For such a system F is multilinear in the joint factors: every term of F is a product
//! of at most one relative rotation R_rel,j(u_j) per joint (and constants), and the angles
//! of different joints enter different factors. So a mixed partial derivative
//! D^alpha F (alpha = derivative orders per angle) is F with every joint factor replaced
//! by its own derivative of the joint's order, where terms that do not contain a joint
//! with a non-zero order drop out. The derivatives of Rot(a, t) = I + sin t \[a\]x +
//! (1 - cos t) \[a\]x^2 are sin^(m) t \[a\]x - cos^(m) t \[a\]x^2 (m >= 1). This gives q, DF,
//! D^2 F and D^3 F exactly (to rounding), like the hyper-dual path of
//! [`super::nodal`], at a fraction of its cost.
use super::body::BODY_COORDINATES;
use super::joint::JointKind;
use super::kinematics::cross_matrix;
use super::system::MultibodySystem;
use nalgebra::{Matrix3, Vector3};

/// Whether the fast path applies (no spherical joint).
pub(crate) fn applies(system: &MultibodySystem) -> bool {
    system
        .joints()
        .iter()
        .all(|j| !matches!(j.kind, JointKind::Spherical | JointKind::Free))
}

/// d^m/dt^m Rot(a, t) for a unit axis a.
fn rotation_derivative(axis: &Vector3<f64>, t: f64, m: u8) -> Matrix3<f64> {
    let (s, c) = t.sin_cos();
    let k = cross_matrix(axis);
    let k2 = k * k;
    // (d^m sin, d^m cos)
    let (ds, dc) = match m % 4 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    };
    if m == 0 {
        Matrix3::identity() + k * s + k2 * (1.0 - c)
    } else {
        k * ds - k2 * dc
    }
}

/// Per-body scratch space of [`Derivatives::eval`].
pub(crate) struct Derivatives {
    rot: Vec<Matrix3<f64>>,
    origin: Vec<Vector3<f64>>,
    order: Vec<u32>,
    /// D^alpha F of the last evaluation (n).
    pub q: Vec<f64>,
}

impl Derivatives {
    /// Scratch space for `system`.
    pub(crate) fn new(system: &MultibodySystem) -> Self {
        let nb = system.bodies().len();
        Derivatives {
            rot: vec![Matrix3::zeros(); nb],
            origin: vec![Vector3::zeros(); nb],
            order: vec![0; nb],
            q: vec![0.0; system.coordinates()],
        }
    }

    /// Writes D^alpha F(u) into `self.q`, alpha\[i\] the derivative order in u_i.
    pub(crate) fn eval(&mut self, system: &MultibodySystem, u: &[f64], alpha: &[u8]) {
        let total: u32 = alpha.iter().map(|&a| u32::from(a)).sum();
        for &j in system.topological_order() {
            let joint = &system.joints()[j];
            let off = system.dof_offset(j);
            let (r_p, o_p, order_p) = match joint.parent {
                None => (Matrix3::identity(), Vector3::zeros(), 0),
                Some(p) => (self.rot[p], self.origin[p], self.order[p]),
            };
            let (r_rel, own) = match &joint.kind {
                JointKind::Revolute { axis } => (
                    rotation_derivative(axis, u[off], alpha[off]),
                    u32::from(alpha[off]),
                ),
                JointKind::Universal { first, second } => (
                    rotation_derivative(first, u[off], alpha[off])
                        * rotation_derivative(second, u[off + 1], alpha[off + 1]),
                    u32::from(alpha[off]) + u32::from(alpha[off + 1]),
                ),
                JointKind::Fixed => (Matrix3::identity(), 0),
                JointKind::Spherical | JointKind::Free => unreachable!("checked by applies()"),
            };
            let k = joint.child;
            let r_k = r_p * r_rel;
            let mut o_k = -(r_k * joint.child_point);
            if own == 0 {
                o_k += o_p + r_p * joint.parent_point;
            }
            self.rot[k] = r_k;
            self.origin[k] = o_k;
            self.order[k] = order_p + own;
        }
        for (k, body) in system.bodies().iter().enumerate() {
            let o = BODY_COORDINATES * k;
            let q = &mut self.q[o..o + BODY_COORDINATES];
            if self.order[k] != total {
                q.fill(0.0);
                continue;
            }
            let phi = self.origin[k] + self.rot[k] * body.centre_of_mass;
            q[..3].copy_from_slice(phi.as_slice());
            for col in 0..3 {
                let d = self.rot[k] * body.principal_axes.column(col);
                q[3 + 3 * col..6 + 3 * col].copy_from_slice(d.as_slice());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanics::models::index_finger;
    use crate::mechanics::nodal::{third_derivative_contracted_dual, NodalKinematics};
    use nalgebra::DVector;

    #[test]
    fn matches_the_hyper_dual_derivatives_on_the_finger() {
        let system = index_finger();
        assert!(applies(&system));
        for u in [[0.0, 0.0, 0.0], [0.3, 1.1, 0.7], [-0.7, 0.2, 1.2]] {
            let fast = NodalKinematics::new(&system, &u);
            let dual = NodalKinematics::new_dual(&system, &u);
            assert!((&fast.q - &dual.q).amax() < 1e-15);
            assert!((&fast.jacobian - &dual.jacobian).amax() < 1e-15);
            assert!((fast.hessian() - dual.hessian()).amax() < 1e-15);
            // The joint-factor products of this module: a third, independent reference.
            let mut work = Derivatives::new(&system);
            let mut alpha = [0u8; 3];
            let hessian = fast.hessian();
            for j in 0..3 {
                alpha[j] += 1;
                work.eval(&system, &u, &alpha);
                let col = DVector::from_column_slice(&work.q);
                assert!((&col - fast.jacobian.column(j)).amax() < 1e-15);
                for k in 0..3 {
                    alpha[k] += 1;
                    work.eval(&system, &u, &alpha);
                    alpha[k] -= 1;
                    let col = DVector::from_column_slice(&work.q);
                    assert!((&col - hessian.column(3 * j + k)).amax() < 1e-15);
                }
                alpha[j] -= 1;
            }
            let mu = DVector::from_vec(vec![0.3, -1.2, 0.8]);
            let y = DVector::from_fn(36, |i, _| ((i * 7) % 11) as f64 - 5.0);
            let a = crate::mechanics::nodal::third_derivative_contracted(&system, &u, &mu, &y);
            let b = third_derivative_contracted_dual(&system, &u, &mu, &y);
            assert!((&a - &b).amax() < 1e-13, "{a} {b}");
        }
    }
}
