//! First derivatives of the director null space matrix P(q) without re-evaluating P.
//!
//! Every entry of P(q) is a quadratic polynomial in q, so its first derivatives are exact
//! linear functions of q about any reference q*:
//!
//!   dP_ki/dq_a (q) = dP_ki/dq_a (q*) + sum_b d^2 P_ki / dq_a dq_b (q_b - q*_b).
//!
//! The redundant transcription keeps the non-zero first derivatives at q* = q_0 and the
//! constant second derivatives as sparse lists (computed once) and contracts them with the
//! vectors its callbacks need, in O(non-zeros) per node instead of nq evaluations of P by
//! dual numbers and nq dense nq x d matrices.
use nalgebra::DMatrix;
use num_dual::Dual64;

use crate::mechanics::MultibodySystem;

/// dP/dq at a reference q* and d^2 P/dq^2, as sparse lists.
#[derive(Clone, Debug, Default)]
pub(crate) struct NullSpaceDerivatives {
    reference: Vec<f64>,
    /// (a, k, i, dP_ki/dq_a (q*)), the non-zeros.
    first: Vec<(usize, usize, usize, f64)>,
    /// (a, b, k, i, d^2 P_ki / dq_a dq_b) with a >= b, the non-zeros.
    second: Vec<(usize, usize, usize, usize, f64)>,
}

impl NullSpaceDerivatives {
    /// From the second derivatives (a >= b) and dual-number first derivatives at `reference`.
    pub(crate) fn new(
        system: &MultibodySystem,
        reference: &[f64],
        second: Vec<(usize, usize, usize, usize, f64)>,
    ) -> Self {
        let mut qd: Vec<Dual64> = reference.iter().map(|&v| Dual64::from(v)).collect();
        let mut first = Vec::new();
        for a in 0..reference.len() {
            qd[a].eps = 1.0;
            let dp = system.null_space(&qd);
            qd[a].eps = 0.0;
            for i in 0..dp.ncols() {
                for k in 0..dp.nrows() {
                    let v = dp[(k, i)].eps;
                    if v != 0.0 {
                        first.push((a, k, i, v));
                    }
                }
            }
        }
        NullSpaceDerivatives {
            reference: reference.to_vec(),
            first,
            second,
        }
    }

    /// The constant second derivatives (a, b, k, i, value), a >= b.
    pub(crate) fn second(&self) -> &[(usize, usize, usize, usize, f64)] {
        &self.second
    }

    /// Calls `f(a, k, i, dP_ki/dq_a (q))` for every non-zero term (a term may repeat).
    fn for_each(&self, q: &[f64], mut f: impl FnMut(usize, usize, usize, f64)) {
        for &(a, k, i, v) in &self.first {
            f(a, k, i, v);
        }
        for &(a, b, k, i, v) in &self.second {
            f(a, k, i, v * (q[b] - self.reference[b]));
            if a != b {
                f(b, k, i, v * (q[a] - self.reference[a]));
            }
        }
    }

    /// out(a, i) = sum_k dP_ki/dq_a (q) y_k (nq x d), i.e. d(P^T y)_i / dq_a at fixed y.
    pub(crate) fn transpose_times(&self, q: &[f64], y: &[f64], out: &mut DMatrix<f64>) {
        out.fill(0.0);
        self.for_each(q, |a, k, i, v| out[(a, i)] += v * y[k]);
    }

    /// out(a, k) = sum_i dP_ki/dq_a (q) mu_i (nq x nq), i.e. d(P mu)_k / dq_a at fixed mu.
    pub(crate) fn times(&self, q: &[f64], mu: &[f64], out: &mut DMatrix<f64>) {
        out.fill(0.0);
        self.for_each(q, |a, k, i, v| out[(a, k)] += v * mu[i]);
    }
}
