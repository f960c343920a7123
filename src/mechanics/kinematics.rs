//! Nodal reparametrisation q = F(u), body points and joint angles read back from
//! directors.
//!
//! The generalised coordinates u are the relative joint angles, joint by joint in the
//! system's joint order: one per revolute joint, two per universal joint (first axis,
//! then second), three per spherical joint (a rotation vector, the exponential map), six
//! per free joint (a translation of the joint point in the parent's frame, then a rotation
//! vector), none
//! for a fixed joint. The geometry frame of a child is rotated against its parent's by
//! R_rel(u): Rot(a, u) for a revolute joint, Rot(a_1, u_1) Rot(a_2, u_2) for a universal
//! joint, exp(\[theta\]x) for a spherical one. F fulfils g(F(u)) = 0 identically, and
//! DF(u) is a null space matrix of G(F(u)).
use super::body::BODY_COORDINATES;
use super::joint::JointKind;
use super::scalar::{constant, Real};
use super::system::MultibodySystem;
use nalgebra::{Matrix3, Vector3};

/// Rot(a, t) = I + sin t \[a\]x + (1 - cos t) \[a\]x^2 for a unit axis a.
pub fn axis_rotation<T: Real>(axis: &Vector3<f64>, angle: T) -> Matrix3<T> {
    let (s, c) = (angle.sin(), angle.cos());
    let k = cross_matrix(&axis.map(constant::<T>));
    Matrix3::identity() + k * s + (k * k) * (T::one() - c)
}

/// exp(\[theta\]x) = I + a(s) \[theta\]x + b(s) \[theta\]x^2, s = |theta|^2, with
/// a = sin|theta|/|theta| and b = (1 - cos|theta|)/|theta|^2 (series near 0, so that dual
/// numbers stay exact at theta = 0).
pub fn rotation_vector<T: Real>(theta: &Vector3<T>) -> Matrix3<T> {
    let s = theta.dot(theta);
    let (a, b) = if s.re() < 1e-2 {
        let s2 = s * s;
        let s3 = s2 * s;
        let s4 = s2 * s2;
        (
            T::one() - s / 6.0 + s2 / 120.0 - s3 / 5040.0 + s4 / 362880.0,
            constant::<T>(0.5) - s / 24.0 + s2 / 720.0 - s3 / 40320.0 + s4 / 3628800.0,
        )
    } else {
        let t = s.sqrt();
        (t.sin() / t, (T::one() - t.cos()) / s)
    };
    let k = cross_matrix(theta);
    Matrix3::identity() + k * a + (k * k) * b
}

/// The cross-product matrix \[a\]x with \[a\]x b = a x b.
pub fn cross_matrix<T: Real>(a: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -a[2], a[1], a[2], z, -a[0], -a[1], a[0], z)
}

/// The slice q\[12k + 3i .. 12k + 3i + 3\] as a vector: phi_k (i = 0) or d_i of body k.
#[inline]
pub fn body_vector<T: Real>(q: &[T], k: usize, i: usize) -> Vector3<T> {
    let o = BODY_COORDINATES * k + 3 * i;
    Vector3::new(q[o], q[o + 1], q[o + 2])
}

/// Position x = phi_k + X_I d_I^k of the point with director coordinates X on body k.
pub fn body_point<T: Real>(q: &[T], k: usize, x: &Vector3<f64>) -> Vector3<T> {
    let mut p = body_vector(q, k, 0);
    for i in 0..3 {
        p += body_vector(q, k, i + 1) * constant::<T>(x[i]);
    }
    p
}

/// World vector a_I d_I^k of the direction with director coordinates a on body k.
pub fn body_direction<T: Real>(q: &[T], k: usize, a: &Vector3<f64>) -> Vector3<T> {
    let mut v = Vector3::zeros();
    for i in 0..3 {
        v += body_vector(q, k, i + 1) * constant::<T>(a[i]);
    }
    v
}

/// The rotation R_k of body k's geometry frame, from its directors: R_k = \[d_1 d_2 d_3\] A_k^T.
pub fn geometry_rotation(system: &MultibodySystem, q: &[f64], k: usize) -> Matrix3<f64> {
    let d = Matrix3::from_columns(&[
        body_vector(q, k, 1),
        body_vector(q, k, 2),
        body_vector(q, k, 3),
    ]);
    d * system.bodies()[k].principal_axes.transpose()
}

impl MultibodySystem {
    /// The nodal reparametrisation q = F(u) (writes all n coordinates).
    ///
    /// Parent to child: x_J = o_p + R_p s_p (joint point), R_k = R_p R_rel(u_J),
    /// o_k = x_J - R_k s_k, then phi_k = o_k + R_k c_k and d_I = R_k A_k e_I.
    pub fn configuration<T: Real>(&self, u: &[T], q: &mut [T]) {
        let nb = self.bodies().len();
        let mut rot = vec![Matrix3::<T>::identity(); nb];
        let mut origin = vec![Vector3::<T>::zeros(); nb];
        for &j in self.topological_order() {
            let joint = &self.joints()[j];
            let off = self.dof_offset(j);
            let (r_p, o_p) = match joint.parent {
                None => (Matrix3::identity(), Vector3::zeros()),
                Some(p) => (rot[p], origin[p]),
            };
            let mut joint_point = o_p + r_p * joint.parent_point.map(constant::<T>);
            if matches!(joint.kind, JointKind::Free) {
                joint_point += r_p * Vector3::new(u[off], u[off + 1], u[off + 2]);
            }
            let r_rel = match &joint.kind {
                JointKind::Revolute { axis } => axis_rotation(axis, u[off]),
                JointKind::Universal { first, second } => {
                    axis_rotation(first, u[off]) * axis_rotation(second, u[off + 1])
                }
                JointKind::Spherical => {
                    rotation_vector(&Vector3::new(u[off], u[off + 1], u[off + 2]))
                }
                JointKind::Fixed => Matrix3::identity(),
                JointKind::Free => {
                    rotation_vector(&Vector3::new(u[off + 3], u[off + 4], u[off + 5]))
                }
            };
            let r_k = r_p * r_rel;
            let k = joint.child;
            origin[k] = joint_point - r_k * joint.child_point.map(constant::<T>);
            rot[k] = r_k;
        }
        for (k, body) in self.bodies().iter().enumerate() {
            let o = BODY_COORDINATES * k;
            let phi = origin[k] + rot[k] * body.centre_of_mass.map(constant::<T>);
            for i in 0..3 {
                q[o + i] = phi[i];
            }
            for col in 0..3 {
                let d = rot[k] * body.principal_axes.column(col).map(constant::<T>);
                for i in 0..3 {
                    q[o + 3 + 3 * col + i] = d[i];
                }
            }
        }
    }

    /// F(u) as a new vector of f64.
    pub fn configuration_of(&self, u: &[f64]) -> Vec<f64> {
        let mut q = vec![0.0; self.coordinates()];
        self.configuration(u, &mut q);
        q
    }

    /// Director coordinates of a point given in body k's geometry frame.
    pub fn point_coordinates(&self, k: usize, point: &Vector3<f64>) -> Vector3<f64> {
        self.bodies()[k].director_coordinates(point)
    }

    /// The joint angles u with F(u) = q, read back from the directors (the inverse of
    /// [`MultibodySystem::configuration`] for angles in (-pi, pi]; the rotation vector of
    /// a spherical joint with |theta| < pi).
    pub fn joint_angles(&self, q: &[f64]) -> Vec<f64> {
        let mut u = vec![0.0; self.dofs()];
        for (j, joint) in self.joints().iter().enumerate() {
            let r_p = match joint.parent {
                None => Matrix3::identity(),
                Some(p) => geometry_rotation(self, q, p),
            };
            let r_rel = r_p.transpose() * geometry_rotation(self, q, joint.child);
            let off = self.dof_offset(j);
            match &joint.kind {
                JointKind::Revolute { axis } => u[off] = angle_about(&r_rel, axis),
                JointKind::Universal { first, second } => {
                    // R_rel a_2 = Rot(a_1, u_1) a_2: the angle that turns a_2 about a_1.
                    let v = r_rel * second;
                    let u1 = first.dot(&second.cross(&v)).atan2(second.dot(&v));
                    let rest = axis_rotation(first, u1).transpose() * r_rel;
                    u[off] = u1;
                    u[off + 1] = angle_about(&rest, second);
                }
                JointKind::Spherical => {
                    let theta = rotation_log(&r_rel);
                    u[off..off + 3].copy_from_slice(theta.as_slice());
                }
                JointKind::Fixed => {}
                JointKind::Free => {
                    // x_J(child) = o_p + R_p (s_p + t).
                    let x_child = self.child_joint_point(q, joint);
                    let x_parent = self.parent_joint_point(q, joint);
                    let t = r_p.transpose() * (x_child - x_parent);
                    u[off..off + 3].copy_from_slice(t.as_slice());
                    let theta = rotation_log(&r_rel);
                    u[off + 3..off + 6].copy_from_slice(theta.as_slice());
                }
            }
        }
        u
    }
}

/// The angle t of a rotation R = Rot(a, t) about the unit axis a.
fn angle_about(r: &Matrix3<f64>, axis: &Vector3<f64>) -> f64 {
    let w = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    (0.5 * w.dot(axis)).atan2(0.5 * (r.trace() - 1.0))
}

/// The rotation vector theta with exp(\[theta\]x) = R, |theta| < pi.
fn rotation_log(r: &Matrix3<f64>) -> Vector3<f64> {
    let w = 0.5
        * Vector3::new(
            r[(2, 1)] - r[(1, 2)],
            r[(0, 2)] - r[(2, 0)],
            r[(1, 0)] - r[(0, 1)],
        );
    let s = w.norm();
    let c = 0.5 * (r.trace() - 1.0);
    let t = s.atan2(c);
    if s < 1e-12 {
        w
    } else {
        w * (t / s)
    }
}
