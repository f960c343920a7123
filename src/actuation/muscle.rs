//! A Hill-type muscle-tendon unit with a rigid tendon (De Groote et al. 2016): pennation at
//! constant fibre width, fibre damping, force along the tendon.
use super::curves::{active_force_length, force_velocity, passive_force_length};
use super::path::MusclePath;
use crate::mechanics::scalar::Real;

/// Fibre damping beta of OpenSim's DeGrooteFregly2016Muscle.
pub const FIBRE_DAMPING: f64 = 0.01;
/// Maximum contraction velocity in optimal fibre lengths per second.
pub const MAX_CONTRACTION_VELOCITY: f64 = 10.0;

/// One muscle-tendon unit.
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleTendonUnit {
    /// Name (e.g. FDP).
    pub name: String,
    /// Maximum isometric force F_max \[N\].
    pub max_isometric_force: f64,
    /// Optimal fibre length l_opt \[m\].
    pub optimal_fibre_length: f64,
    /// Pennation angle at the optimal fibre length alpha0 \[rad\].
    pub pennation_at_optimal: f64,
    /// Maximum contraction velocity v_max \[m/s\] (default 10 l_opt per second).
    pub max_contraction_velocity: f64,
    /// Fibre damping beta (default 0.01).
    pub fibre_damping: f64,
    /// The muscle-tendon path l_MT(u) - l_ts.
    pub path: MusclePath,
}

/// The fibre state at one instant, normalised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FibreState<T> {
    /// l~ = l_M / l_opt.
    pub length: T,
    /// v~ = (dl_MT/dt) cos(alpha) / v_max.
    pub velocity: T,
    /// cos(alpha).
    pub cos_pennation: T,
}

impl MuscleTendonUnit {
    /// A unit with OpenSim's default v_max = 10 l_opt/s and beta = 0.01.
    pub fn new(name: &str, f_max: f64, l_opt: f64, alpha0: f64, path: MusclePath) -> Self {
        MuscleTendonUnit {
            name: name.to_string(),
            max_isometric_force: f_max,
            optimal_fibre_length: l_opt,
            pennation_at_optimal: alpha0,
            max_contraction_velocity: MAX_CONTRACTION_VELOCITY * l_opt,
            fibre_damping: FIBRE_DAMPING,
            path,
        }
    }

    /// The constant fibre width w = l_opt sin(alpha0).
    pub fn fibre_width(&self) -> f64 {
        self.optimal_fibre_length * self.pennation_at_optimal.sin()
    }

    /// Fibre state from x = l_MT - l_ts and its rate dx/dt:
    /// l_M = sqrt(x^2 + w^2), cos(alpha) = x / l_M, l~ = l_M / l_opt,
    /// v~ = (dx/dt) cos(alpha) / v_max.
    pub fn fibre<T: Real>(&self, x: T, rate: T) -> FibreState<T> {
        let w = self.fibre_width();
        let lm = (x * x + w * w).sqrt();
        let cos = x / lm;
        FibreState {
            length: lm / self.optimal_fibre_length,
            velocity: rate * cos / self.max_contraction_velocity,
            cos_pennation: cos,
        }
    }

    /// Tendon force F = F_max (a f_L(l~) f_V(v~) + f_PE(l~) + beta v~) cos(alpha) \[N\]
    /// from x = l_MT - l_ts, dx/dt and the activation a.
    pub fn force<T: Real>(&self, x: T, rate: T, activation: T) -> T {
        let s = self.fibre(x, rate);
        (activation * active_force_length(s.length) * force_velocity(s.velocity)
            + passive_force_length(s.length)
            + s.velocity * self.fibre_damping)
            * s.cos_pennation
            * self.max_isometric_force
    }

    /// The generalised force Q_j = r_j(u) F(l_MT(u), -r(u) . du, a) on the coordinates
    /// (principle of virtual work, r = -dl_MT/du), at configuration u, velocity du and
    /// activation a.
    pub fn generalised_force<T: Real>(&self, u: &[T], du: &[T], activation: T) -> Vec<T> {
        let r = self.path.moment_arms(u);
        let x = self.path.length(u);
        let mut rate = T::zero();
        for (rj, v) in r.iter().zip(du) {
            rate -= *rj * *v;
        }
        let f = self.force(x, rate, activation);
        r.into_iter().map(|rj| rj * f).collect()
    }

    /// (F, fibre state) at configuration u and velocity du (f64).
    pub fn state(&self, u: &[f64], du: &[f64], activation: f64) -> (f64, FibreState<f64>) {
        let r = self.path.moment_arms(u);
        let x = self.path.length(u);
        let rate: f64 = -r.iter().zip(du).map(|(a, b)| a * b).sum::<f64>();
        (self.force(x, rate, activation), self.fibre(x, rate))
    }
}
