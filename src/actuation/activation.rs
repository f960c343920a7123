//! De Groote et al. (2016)'s smooth first-order activation dynamics.
use crate::mechanics::scalar::Real;
use num_dual::HyperDual64;

/// Activation dynamics: time constants and smoothness.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActivationDynamics {
    /// Activation time constant tau_a \[s\] (default 0.015).
    pub activation_time: f64,
    /// Deactivation time constant tau_d \[s\] (default 0.060).
    pub deactivation_time: f64,
    /// Smoothness b of the tanh switch (default 10).
    pub smoothness: f64,
}

impl Default for ActivationDynamics {
    fn default() -> Self {
        ActivationDynamics {
            activation_time: 0.015,
            deactivation_time: 0.060,
            smoothness: 10.0,
        }
    }
}

impl ActivationDynamics {
    /// da/dt = [ (f + 1/2) / (tau_a (1/2 + 3/2 a)) + (1/2 + 3/2 a)(1/2 - f) / tau_d ] (e - a),
    /// f = 1/2 tanh(b (e - a)).
    pub fn rate<T: Real>(&self, excitation: T, activation: T) -> T {
        let diff = excitation - activation;
        let f = (diff * self.smoothness).tanh() * 0.5;
        let k = activation * 1.5 + 0.5;
        ((f + 0.5) / (k * self.activation_time) + k * (-f + 0.5) / self.deactivation_time) * diff
    }

    /// The midpoint rule's residual on one interval:
    /// (a_{n+1} - a_n)/dt - da/dt(e_n, (a_n + a_{n+1})/2).
    pub fn midpoint_residual<T: Real>(&self, dt: f64, a0: T, a1: T, e: T) -> T {
        (a1 - a0) / dt - self.rate(e, (a0 + a1) * 0.5)
    }

    /// Value, gradient and Hessian of the midpoint residual in (a_n, a_{n+1}, e_n).
    pub fn midpoint_derivatives(
        &self,
        dt: f64,
        a0: f64,
        a1: f64,
        e: f64,
    ) -> (f64, [f64; 3], [[f64; 3]; 3]) {
        let x = [a0, a1, e];
        let mut grad = [0.0; 3];
        let mut hess = [[0.0; 3]; 3];
        let mut value = 0.0;
        for i in 0..3 {
            for j in 0..=i {
                let mut y = x.map(HyperDual64::from);
                y[i].eps1 = 1.0;
                y[j].eps2 = 1.0;
                let r = self.midpoint_residual(dt, y[0], y[1], y[2]);
                value = r.re;
                hess[i][j] = r.eps1eps2;
                hess[j][i] = r.eps1eps2;
                if i == j {
                    grad[i] = r.eps1;
                }
            }
        }
        (value, grad, hess)
    }
}
