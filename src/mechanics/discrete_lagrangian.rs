//! The midpoint discrete Lagrangian in the redundant coordinates.
//!
//! L_d(q_a, q_b) = dt \[ 1/2 ((q_b - q_a)/dt)^T M ((q_b - q_a)/dt) - V((q_a + q_b)/2) \],
//! with the constant director mass matrix M and the gravitational potential V (linear in
//! q, so that grad V is constant).
use super::system::MultibodySystem;
use nalgebra::DVector;

/// The midpoint discrete Lagrangian of a system for the time step dt.
#[derive(Clone, Debug)]
pub struct MidpointLagrangian {
    /// Diagonal of M.
    pub mass: DVector<f64>,
    /// The constant gradient of V.
    pub potential_gradient: DVector<f64>,
    /// Time step \[s\].
    pub dt: f64,
}

impl MidpointLagrangian {
    /// The midpoint discrete Lagrangian of `system` for the step `dt`.
    pub fn new(system: &MultibodySystem, dt: f64) -> Self {
        MidpointLagrangian {
            mass: DVector::from_vec(system.mass_diagonal()),
            potential_gradient: DVector::from_vec(system.potential_gradient()),
            dt,
        }
    }

    /// L_d(q_a, q_b).
    pub fn value(&self, qa: &DVector<f64>, qb: &DVector<f64>) -> f64 {
        let v = (qb - qa) / self.dt;
        let mid = (qa + qb) * 0.5;
        self.dt * (0.5 * v.component_mul(&self.mass).dot(&v) - self.potential_gradient.dot(&mid))
    }

    /// D1 L_d(q_a, q_b) = - M (q_b - q_a)/dt - dt/2 grad V.
    pub fn d1(&self, qa: &DVector<f64>, qb: &DVector<f64>) -> DVector<f64> {
        -(qb - qa).component_mul(&self.mass) / self.dt - &self.potential_gradient * (0.5 * self.dt)
    }

    /// D2 L_d(q_a, q_b) = M (q_b - q_a)/dt - dt/2 grad V.
    pub fn d2(&self, qa: &DVector<f64>, qb: &DVector<f64>) -> DVector<f64> {
        (qb - qa).component_mul(&self.mass) / self.dt - &self.potential_gradient * (0.5 * self.dt)
    }
}

impl MidpointLagrangian {
    /// The world angular momentum about `point` of the motion from q_a to q_b (one step):
    /// L = sum_k (phi_k - point) x m_k (phi_k^b - phi_k^a)/dt + sum_I d_I x E_I (d_I^b - d_I^a)/dt,
    /// evaluated at q_a (the same at q_b: each block's cross product with its own
    /// difference vanishes). Discrete Noether: it is constant on every step of an unforced
    /// motion invariant under rotations about `point`.
    pub fn angular_momentum(
        &self,
        qa: &DVector<f64>,
        qb: &DVector<f64>,
        point: &nalgebra::Vector3<f64>,
    ) -> nalgebra::Vector3<f64> {
        let mut l = nalgebra::Vector3::zeros();
        for block in 0..qa.len() / 3 {
            let a = qa.fixed_rows::<3>(3 * block).into_owned();
            let b = qb.fixed_rows::<3>(3 * block).into_owned();
            let arm = if block % 4 == 0 { a - point } else { a };
            l += arm.cross(&((b - a) * (self.mass[3 * block] / self.dt)));
        }
        l
    }
}
