//! Holonomic constraints g(q) = 0 of a multibody system and the null space matrix P(q).
//!
//! Internal constraints of body k (orthonormal directors):
//! 1/2 (d_I . d_I - 1) = 0 (I = 1, 2, 3), d_1 . d_2 = d_1 . d_3 = d_2 . d_3 = 0.
//! Joint constraints: the joint points coincide, x_p - x_c = 0 (3), and
//! - revolute about n (fixed in the parent): n . b_1 = n . b_2 = 0 with b_1, b_2 child-fixed
//!   and orthogonal to the axis;
//! - universal: n_1 . n_2 = 0 with n_1 parent-fixed, n_2 child-fixed;
//! - fixed: e^p_1 . e^c_2 = e^p_1 . e^c_3 = e^p_2 . e^c_3 = 0 (geometry axes);
//! - spherical: none more.
use super::body::BODY_COORDINATES;
use super::joint::{Joint, JointKind};
use super::kinematics::{body_direction, body_point, body_vector, cross_matrix};
use super::scalar::{constant, Real};
use super::system::MultibodySystem;
use nalgebra::{DMatrix, Vector3};

/// Two unit vectors orthogonal to the unit vector a and to each other.
pub fn orthogonal_pair(a: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let helper = if a.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let b1 = a.cross(&helper).normalize();
    let b2 = a.cross(&b1);
    (b1, b2)
}

impl MultibodySystem {
    /// World position of joint `joint`'s point as seen from its parent (the fixed base's
    /// point for a base joint).
    pub fn parent_joint_point<T: Real>(&self, q: &[T], joint: &Joint) -> Vector3<T> {
        match joint.parent {
            None => joint.parent_point.map(constant::<T>),
            Some(p) => body_point(q, p, &self.point_coordinates(p, &joint.parent_point)),
        }
    }

    /// World position of joint `joint`'s point as seen from its child.
    pub fn child_joint_point<T: Real>(&self, q: &[T], joint: &Joint) -> Vector3<T> {
        body_point(
            q,
            joint.child,
            &self.point_coordinates(joint.child, &joint.child_point),
        )
    }

    /// World vector of a direction fixed in the parent's geometry frame (world frame for
    /// the base).
    fn parent_direction<T: Real>(&self, q: &[T], joint: &Joint, a: &Vector3<f64>) -> Vector3<T> {
        match joint.parent {
            None => a.map(constant::<T>),
            Some(p) => body_direction(q, p, &self.bodies()[p].director_direction(a)),
        }
    }

    /// World vector of a direction fixed in the child's geometry frame.
    fn child_direction<T: Real>(&self, q: &[T], joint: &Joint, a: &Vector3<f64>) -> Vector3<T> {
        let k = joint.child;
        body_direction(q, k, &self.bodies()[k].director_direction(a))
    }

    /// The constraints g(q) (m values): first the six internal ones of every body, then the
    /// joints' in joint order.
    pub fn constraints<T: Real>(&self, q: &[T], g: &mut [T]) {
        let mut r = 0;
        for k in 0..self.bodies().len() {
            let d = [
                body_vector(q, k, 1),
                body_vector(q, k, 2),
                body_vector(q, k, 3),
            ];
            for di in &d {
                g[r] = (di.dot(di) - T::one()) * 0.5;
                r += 1;
            }
            for (a, b) in [(0, 1), (0, 2), (1, 2)] {
                g[r] = d[a].dot(&d[b]);
                r += 1;
            }
        }
        for joint in self.joints() {
            if matches!(joint.kind, JointKind::Free) {
                continue;
            }
            let gap = self.parent_joint_point(q, joint) - self.child_joint_point(q, joint);
            for i in 0..3 {
                g[r] = gap[i];
                r += 1;
            }
            match &joint.kind {
                JointKind::Revolute { axis } => {
                    let n = self.parent_direction(q, joint, axis);
                    let (b1, b2) = orthogonal_pair(axis);
                    g[r] = n.dot(&self.child_direction(q, joint, &b1));
                    g[r + 1] = n.dot(&self.child_direction(q, joint, &b2));
                    r += 2;
                }
                JointKind::Universal { first, second } => {
                    let n1 = self.parent_direction(q, joint, first);
                    g[r] = n1.dot(&self.child_direction(q, joint, second));
                    r += 1;
                }
                JointKind::Fixed => {
                    let e = [Vector3::x(), Vector3::y(), Vector3::z()];
                    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
                        g[r] = self
                            .parent_direction(q, joint, &e[a])
                            .dot(&self.child_direction(q, joint, &e[b]));
                        r += 1;
                    }
                }
                JointKind::Spherical | JointKind::Free => {}
            }
        }
        debug_assert_eq!(r, self.constraint_count());
    }

    /// g(q) as a new vector of f64.
    pub fn constraint_values(&self, q: &[f64]) -> Vec<f64> {
        let mut g = vec![0.0; self.constraint_count()];
        self.constraints(q, &mut g);
        g
    }

    /// The constraint Jacobian G(q) = Dg(q) (m x n), exact, by forward-mode automatic
    /// differentiation of [`MultibodySystem::constraints`].
    pub fn constraint_jacobian(&self, q: &[f64]) -> DMatrix<f64> {
        use num_dual::Dual64;
        let (n, m) = (self.coordinates(), self.constraint_count());
        let mut jac = DMatrix::zeros(m, n);
        let mut qd: Vec<Dual64> = q.iter().map(|&v| Dual64::from(v)).collect();
        let mut g = vec![Dual64::from(0.0); m];
        for c in 0..n {
            qd[c].eps = 1.0;
            self.constraints(&qd, &mut g);
            for r in 0..m {
                jac[(r, c)] = g[r].eps;
            }
            qd[c].eps = 0.0;
        }
        jac
    }

    /// The discrete null space matrix P(q) (n x (n - m)) built from the directors, with
    /// G(q) P(q) = 0 and full column rank.
    ///
    /// Column of a joint axis w (world vector; parent-fixed for revolute and first
    /// universal axes, child-fixed for the second universal axis, the child's geometry
    /// axes for a spherical or free joint, so that P^T f are body-frame torques) through
    /// the joint point x_J (a free joint's three translation columns come first:
    /// dphi_b = e_a of the parent): for every body b moved by the joint,
    /// dphi_b = w x (phi_b - x_J) and dd_I^b = w x d_I^b (Betsch and Leyendecker's
    /// null space method, the twist of a rotation about the joint axis).
    pub fn null_space<T: Real>(&self, q: &[T]) -> DMatrix<T> {
        let mut p = DMatrix::from_element(self.coordinates(), self.dofs(), T::zero());
        for (j, joint) in self.joints().iter().enumerate() {
            let x_j = self.child_joint_point(q, joint);
            let axes: Vec<Vector3<T>> = match &joint.kind {
                JointKind::Revolute { axis } => vec![self.parent_direction(q, joint, axis)],
                JointKind::Universal { first, second } => vec![
                    self.parent_direction(q, joint, first),
                    self.child_direction(q, joint, second),
                ],
                JointKind::Spherical | JointKind::Free => vec![
                    self.child_direction(q, joint, &Vector3::x()),
                    self.child_direction(q, joint, &Vector3::y()),
                    self.child_direction(q, joint, &Vector3::z()),
                ],
                JointKind::Fixed => vec![],
            };
            // A free joint's translations first: every body it moves shifts along the
            // parent's axes (world axes for the base).
            let rotation_offset = if matches!(joint.kind, JointKind::Free) {
                for a in 0..3 {
                    let w = self.parent_direction(q, joint, &Vector3::ith(a, 1.0));
                    let col = self.dof_offset(j) + a;
                    for &b in self.subtree(j) {
                        for i in 0..3 {
                            p[(BODY_COORDINATES * b + i, col)] = w[i];
                        }
                    }
                }
                3
            } else {
                0
            };
            for (a, w) in axes.iter().enumerate() {
                let col = self.dof_offset(j) + rotation_offset + a;
                let wx = cross_matrix(w);
                for &b in self.subtree(j) {
                    let o = BODY_COORDINATES * b;
                    let v = wx * (body_vector(q, b, 0) - x_j);
                    for i in 0..3 {
                        p[(o + i, col)] = v[i];
                    }
                    for d in 1..4 {
                        let v = wx * body_vector(q, b, d);
                        for i in 0..3 {
                            p[(o + 3 * d + i, col)] = v[i];
                        }
                    }
                }
            }
        }
        p
    }
}
