//! Muscle-tendon paths: the muscle-tendon length l_MT(u) as a function of the joint
//! coordinates, and the moment arms r = -dl_MT/du.
use crate::mechanics::scalar::{constant, Real};

/// One monomial c prod_j u_j^{k_j} of a polynomial path.
#[derive(Clone, Debug, PartialEq)]
pub struct Monomial {
    /// The coefficient c \[m / rad^(sum k)\].
    pub coefficient: f64,
    /// The exponents k_j, one per coordinate of the model.
    pub exponents: Vec<u32>,
}

/// How a muscle-tendon unit's length depends on the joint coordinates u. Lengths are given
/// without the tendon slack length l_ts (rigid tendon: l_ts cancels in every fibre
/// quantity), i.e. the path gives l_MT(u) - l_ts.
#[derive(Clone, Debug, PartialEq)]
pub enum MusclePath {
    /// Constant moment arms: l_MT(u) - l_ts = l_0 - sum_j r_j u_j.
    ConstantMomentArms {
        /// l_0 = l_MT(0) - l_ts \[m\].
        length_at_zero: f64,
        /// r_j \[m\] per coordinate (positive: the muscle shortens when u_j grows; 0 for a
        /// joint it does not cross).
        moment_arms: Vec<f64>,
    },
    /// A polynomial l_MT(u) - l_ts = sum_k c_k prod_j u_j^{e_kj} (OpenSim's
    /// PolynomialPathFitter form).
    Polynomial {
        /// The monomials.
        terms: Vec<Monomial>,
    },
}

impl MusclePath {
    /// Number of coordinates the path is written for.
    pub fn dofs(&self) -> usize {
        match self {
            MusclePath::ConstantMomentArms { moment_arms, .. } => moment_arms.len(),
            MusclePath::Polynomial { terms } => terms.first().map_or(0, |t| t.exponents.len()),
        }
    }

    /// l_MT(u) - l_ts \[m\].
    pub fn length<T: Real>(&self, u: &[T]) -> T {
        match self {
            MusclePath::ConstantMomentArms {
                length_at_zero,
                moment_arms,
            } => {
                let mut l = constant::<T>(*length_at_zero);
                for (r, x) in moment_arms.iter().zip(u) {
                    l -= *x * *r;
                }
                l
            }
            MusclePath::Polynomial { terms } => {
                let mut l = T::zero();
                for t in terms {
                    let mut m = constant::<T>(t.coefficient);
                    for (k, x) in t.exponents.iter().zip(u) {
                        if *k > 0 {
                            m *= x.powi(*k as i32);
                        }
                    }
                    l += m;
                }
                l
            }
        }
    }

    /// The moment arms r_j(u) = -d l_MT / d u_j \[m\].
    pub fn moment_arms<T: Real>(&self, u: &[T]) -> Vec<T> {
        match self {
            MusclePath::ConstantMomentArms { moment_arms, .. } => {
                moment_arms.iter().map(|&r| constant::<T>(r)).collect()
            }
            MusclePath::Polynomial { terms } => {
                let mut r = vec![T::zero(); u.len()];
                for t in terms {
                    for (j, rj) in r.iter_mut().enumerate() {
                        let kj = t.exponents[j];
                        if kj == 0 {
                            continue;
                        }
                        let mut m = constant::<T>(-t.coefficient * kj as f64);
                        for (i, (k, x)) in t.exponents.iter().zip(u).enumerate() {
                            let p = if i == j { *k - 1 } else { *k };
                            if p > 0 {
                                m *= x.powi(p as i32);
                            }
                        }
                        *rj += m;
                    }
                }
                r
            }
        }
    }

    /// Whether the muscle crosses coordinate j (a nonzero moment arm or a monomial in u_j).
    pub fn crosses(&self, j: usize) -> bool {
        match self {
            MusclePath::ConstantMomentArms { moment_arms, .. } => moment_arms[j] != 0.0,
            MusclePath::Polynomial { terms } => terms
                .iter()
                .any(|t| t.exponents[j] > 0 && t.coefficient != 0.0),
        }
    }
}
