//! The muscle criteria and the reserve penalty, with exact derivatives in x.
use super::layout::MuscleLayout;
use super::problem::{MuscleQuantity, MuscleTerm, Reserves};
use super::state::MuscleState;

/// |y|^p and its first two derivatives.
fn power(y: f64, p: f64) -> (f64, f64, f64) {
    let a = y.abs();
    if p == 2.0 {
        return (y * y, 2.0 * y, 2.0);
    }
    (
        a.powf(p),
        p * a.powf(p - 1.0) * y.signum(),
        p * (p - 1.0) * a.powf(p - 2.0),
    )
}

impl MuscleTerm {
    /// J = dt sum_n sum_m w_m |y_{n,m}|^p (without the term's weight), y = e_n or
    /// a_{n+1/2} = (a_n + a_{n+1})/2.
    pub fn value(&self, dt: f64, s: &MuscleState) -> f64 {
        let mut j = 0.0;
        for n in 0..s.e.len() {
            for m in 0..s.e[n].len() {
                j += self.muscle_weight(m) * power(self.argument(s, n, m), self.exponent).0;
            }
        }
        dt * j
    }

    fn argument(&self, s: &MuscleState, n: usize, m: usize) -> f64 {
        match self.quantity {
            MuscleQuantity::Excitation => s.e[n][m],
            MuscleQuantity::Activation => 0.5 * (s.a[n][m] + s.a[n + 1][m]),
        }
    }

    /// Adds scale * dJ/dx to `grad`.
    pub fn add_gradient(
        &self,
        l: &MuscleLayout,
        dt: f64,
        s: &MuscleState,
        scale: f64,
        grad: &mut [f64],
    ) {
        for n in 0..l.intervals {
            for m in 0..l.muscles {
                let d1 = scale
                    * dt
                    * self.muscle_weight(m)
                    * power(self.argument(s, n, m), self.exponent).1;
                match self.quantity {
                    MuscleQuantity::Excitation => grad[l.excitation(n, m)] += d1,
                    MuscleQuantity::Activation => {
                        grad[l.activation(n, m)] += 0.5 * d1;
                        grad[l.activation(n + 1, m)] += 0.5 * d1;
                    }
                }
            }
        }
    }

    /// Emits scale * d^2J/dx_i dx_j for i >= j (each unordered pair once).
    pub fn add_hessian(
        &self,
        l: &MuscleLayout,
        dt: f64,
        s: &MuscleState,
        scale: f64,
        emit: &mut dyn FnMut(usize, usize, f64),
    ) {
        for n in 0..l.intervals {
            for m in 0..l.muscles {
                let d2 = scale
                    * dt
                    * self.muscle_weight(m)
                    * power(self.argument(s, n, m), self.exponent).2;
                match self.quantity {
                    MuscleQuantity::Excitation => {
                        let i = l.excitation(n, m);
                        emit(i, i, d2);
                    }
                    MuscleQuantity::Activation => {
                        let (i, k) = (l.activation(n, m), l.activation(n + 1, m));
                        emit(i, i, 0.25 * d2);
                        emit(k, i, 0.25 * d2);
                        emit(k, k, 0.25 * d2);
                    }
                }
            }
        }
    }
}

impl Reserves {
    /// The penalty w dt sum_n |rho_n|^2.
    pub fn penalty(&self, dt: f64, s: &MuscleState) -> f64 {
        self.weight * dt * s.rho.iter().flatten().map(|r| r * r).sum::<f64>()
    }
}
