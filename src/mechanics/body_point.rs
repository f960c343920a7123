//! A point fixed on a body (a fingertip, a hand) and its exact derivatives.
//!
//! The position x = phi_k + X_I d_I^k is linear in q, so with q = F(u):
//! dx/du = C DF(u) and d^2 (w . x)/du^2 = D^2F(u)\[C^T w\], with C the 3 x n selection.
use super::body::BODY_COORDINATES;
use super::kinematics::body_point;
use super::nodal::NodalKinematics;
use super::system::MultibodySystem;
use nalgebra::{DMatrix, DVector, Vector3};

/// A point fixed on body `body`, given by its director coordinates X.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyPoint {
    /// The body's index.
    pub body: usize,
    /// Director coordinates X of the point (x = phi + X_I d_I).
    pub coordinates: Vector3<f64>,
}

impl BodyPoint {
    /// The point given in body `body`'s geometry frame.
    pub fn new(system: &MultibodySystem, body: usize, point: &Vector3<f64>) -> Self {
        BodyPoint {
            body,
            coordinates: system.point_coordinates(body, point),
        }
    }

    /// Position x(q) \[m\].
    pub fn position(&self, q: &[f64]) -> Vector3<f64> {
        body_point(q, self.body, &self.coordinates)
    }

    /// C^T w (n): the vector with C^T w . q = w . x(q).
    pub fn transpose_times(&self, n: usize, w: &Vector3<f64>) -> DVector<f64> {
        let mut out = DVector::zeros(n);
        let o = BODY_COORDINATES * self.body;
        for i in 0..3 {
            out[o + i] = w[i];
            for a in 0..3 {
                out[o + 3 + 3 * a + i] = self.coordinates[a] * w[i];
            }
        }
        out
    }

    /// dx/du = C DF(u) (3 x d).
    pub fn jacobian(&self, node: &NodalKinematics) -> DMatrix<f64> {
        DMatrix::from_fn(3, node.dofs(), |i, j| self.jacobian_entry(node, i, j))
    }

    /// Entry (i, j) of dx/du = C DF(u): dx_i/du_j.
    pub fn jacobian_entry(&self, node: &NodalKinematics, i: usize, j: usize) -> f64 {
        let o = BODY_COORDINATES * self.body;
        let mut v = node.jacobian[(o + i, j)];
        for a in 0..3 {
            v += self.coordinates[a] * node.jacobian[(o + 3 + 3 * a + i, j)];
        }
        v
    }

    /// d^2 (w . x)/du^2 = D^2F(u)\[C^T w\] (d x d).
    pub fn hessian_contracted(&self, node: &NodalKinematics, w: &Vector3<f64>) -> DMatrix<f64> {
        node.hessian_contracted(&self.transpose_times(node.q.len(), w))
    }

    /// [`BodyPoint::hessian_contracted`] into `out` (d x d, overwritten), with C^T w in a
    /// per-thread buffer: allocation-free after the first call on a thread for trees of
    /// revolute, universal and fixed joints.
    pub fn hessian_contracted_into(
        &self,
        node: &NodalKinematics,
        w: &Vector3<f64>,
        out: &mut DMatrix<f64>,
    ) {
        thread_local! {
            static CTW: std::cell::RefCell<DVector<f64>> = std::cell::RefCell::new(DVector::zeros(0));
        }
        CTW.with_borrow_mut(|ctw| {
            let n = node.q.len();
            if ctw.len() != n {
                *ctw = DVector::zeros(n);
            }
            ctw.fill(0.0);
            let o = BODY_COORDINATES * self.body;
            for i in 0..3 {
                ctw[o + i] = w[i];
                for a in 0..3 {
                    ctw[o + 3 + 3 * a + i] = self.coordinates[a] * w[i];
                }
            }
            node.hessian_contracted_into(ctw, out);
        });
    }
}
