//! The rigid-tendon Hill curves of De Groote et al. (2016), with OpenSim's constants
//! (opensim-core `DeGrooteFregly2016Muscle`).
//!
//! Every curve is generic over [`Real`]: the same code runs on `f64` and on num-dual's dual
//! numbers, so its exact derivatives come from the code that computes its value
//! ([`with_derivatives`] gives f, f' and f'' of any of them).
use crate::mechanics::scalar::{constant, Real};
use num_dual::Dual2_64;

/// (b1i, b2i, b3i, b4i) of the active force-length curve, i = 1..3.
pub const FORCE_LENGTH: [[f64; 4]; 3] = [
    [
        0.815_067_113_424_354_2,
        1.055_033_428_970_575,
        0.162_384_573_599_574,
        0.063_303_448_465_465,
    ],
    [
        0.433_004_984_392_647,
        0.716_775_413_397_760,
        -0.029_947_116_970_696,
        0.200_356_847_296_188,
    ],
    [0.1, 1.0, 0.353_553_390_593_274, 0.0],
];

/// (d1, d2, d3, d4) of the force-velocity curve.
pub const FORCE_VELOCITY: [f64; 4] = [
    -0.321_134_612_798_980_8,
    -8.149,
    -0.374,
    0.882_532_773_324_991_2,
];

/// Passive curve: strain at one normalised force (0.6) and shape factor (4).
pub const PASSIVE_STRAIN: f64 = 0.6;
/// Passive curve shape factor kPE.
pub const PASSIVE_SHAPE: f64 = 4.0;
/// Normalised fibre length at which the passive force is zero.
pub const PASSIVE_MIN_LENGTH: f64 = 0.2;

/// Active force-length f_L(l) = sum_{i=1..3} b1i exp(-1/2 (l - b2i)^2 / (b3i + b4i l)^2).
pub fn active_force_length<T: Real>(l: T) -> T {
    let mut f = T::zero();
    for [b1, b2, b3, b4] in FORCE_LENGTH {
        let width = l * b4 + b3;
        let dev = l - b2;
        f += (-(dev * dev) / (width * width) * 0.5).exp() * b1;
    }
    f
}

/// Passive force-length f_PE(l) = (exp(kPE (l - 1)/e0) - c) / (exp(kPE) - c),
/// c = exp(kPE (0.2 - 1)/e0), kPE = 4, e0 = 0.6 (zero at l = 0.2, one at l = 1 + e0).
pub fn passive_force_length<T: Real>(l: T) -> T {
    let c = (PASSIVE_SHAPE * (PASSIVE_MIN_LENGTH - 1.0) / PASSIVE_STRAIN).exp();
    let num = ((l - 1.0) * (PASSIVE_SHAPE / PASSIVE_STRAIN)).exp() - c;
    num / (PASSIVE_SHAPE.exp() - c)
}

/// Force-velocity f_V(v) = d1 ln((d2 v + d3) + sqrt((d2 v + d3)^2 + 1)) + d4 (v < 0 is
/// shortening; f_V(0) = 1, f_V(-1) = 0).
pub fn force_velocity<T: Real>(v: T) -> T {
    let [d1, d2, d3, d4] = FORCE_VELOCITY;
    let s = v * d2 + d3;
    (s + (s * s + 1.0).sqrt()).ln() * d1 + constant::<T>(d4)
}

/// (f(x), f'(x), f''(x)) of a curve, exact (second-order dual numbers).
pub fn with_derivatives(curve: impl Fn(Dual2_64) -> Dual2_64, x: f64) -> (f64, f64, f64) {
    let r = curve(Dual2_64::from_re(x).derivative());
    (r.re, r.v1, r.v2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curve_anchors() {
        assert!((active_force_length::<f64>(1.0) - 1.0).abs() < 1e-6);
        assert!((passive_force_length::<f64>(1.0) - 0.018_228_8).abs() < 1e-7);
        assert!(passive_force_length::<f64>(PASSIVE_MIN_LENGTH).abs() < 1e-15);
        assert!((force_velocity::<f64>(0.0) - 1.0).abs() < 1e-12);
        assert!(force_velocity::<f64>(-1.0).abs() < 1e-12);
    }
}
