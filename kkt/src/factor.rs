//! The factorisation driver: a static AMD order, refined by delaying the
//! pivots that fail the pivot tests, and the inertia of the result.
//!
//! For a nonsingular symmetric `A` with `P A P^T = L D L^T`, Sylvester's law
//! of inertia gives the inertia of `A` as the signs of the pivots `d_k`:
//! the number of negative eigenvalues is `#{k : d_k < 0}` (MA27's INFO(15),
//! the count Ipopt's inertia correction compares with the number of
//! constraints). A pivot that is zero (the zero (2,2) block of a KKT matrix
//! ordered before its primal neighbours) or too small for the threshold test
//! is moved behind the row that needs it; after the move its Schur
//! complement value `d = -sum_j a_kj^2 / d_j + ...` is used instead. When a
//! zero pivot is a root of the elimination tree, or the delay budget is
//! spent, the matrix is reported rank deficient with its numerical rank.

use crate::ldl::{self, Breakdown, Numeric, PivotTests, Symbolic, ROOT};
use crate::ordering;
use crate::pattern::{self, Triplets};
use crate::scaling;

/// A factorisation `P A P^T = L D L^T`.
#[derive(Debug, Clone)]
pub struct Factor {
    /// `order[k]`: the original index of pivot k.
    pub order: Vec<usize>,
    /// Symbolic factor (column pointers of `L`).
    pub symbolic: Symbolic,
    /// `L` and `D`; a skipped (zero) pivot has `d_k = +inf`.
    pub numeric: Numeric,
    /// Number of negative pivots.
    pub negative: usize,
    /// Numerical rank (n minus the skipped pivots).
    pub rank: usize,
    /// Number of pivots delayed in this factorisation.
    pub delays: usize,
    /// The symmetric scaling `s`: the factor is that of `S A S`.
    pub scale: Vec<f64>,
}

/// A pivot whose diagonal is below this fraction of its row's largest
/// entry (after equilibration) is moved behind its first neighbour before
/// the factorisation.
pub const DEFER_RATIO: f64 = 1e-6;

/// The largest number of delays tried before the matrix is declared
/// rank deficient.
pub fn delay_budget(n: usize) -> usize {
    16 + n / 16
}

/// Factorises `S A S` (triplets `t`, values `values`, `S` its
/// equilibration) starting from `order`.
pub fn factorize(t: &Triplets, values: &[f64], order: Vec<usize>, tests: PivotTests) -> Factor {
    let scale = scaling::equilibrate(t, values);
    let scaled = scaling::scaled(t, values, &scale);
    let mut order = order;
    ordering::defer_small_diagonals(t, &scaled, &mut order, DEFER_RATIO);
    let mut f = factorize_unscaled(t, &scaled, order, tests);
    f.scale = scale;
    f
}

fn factorize_unscaled(
    t: &Triplets,
    values: &[f64],
    order: Vec<usize>,
    tests: PivotTests,
) -> Factor {
    let mut order = order;
    let budget = delay_budget(t.n);
    let mut delays = 0;
    loop {
        let inverse = ordering::inverse(&order);
        let b = pattern::upper_csc(t, &inverse, values);
        let symbolic = Symbolic::new(&b);
        let breakdown = match ldl::factorize(&b, &symbolic, tests) {
            Ok(numeric) => return finish(order, symbolic, numeric, delays),
            Err(e) => e,
        };
        let moved = match breakdown {
            Breakdown::ZeroPivot(k) if symbolic.parent[k] != ROOT => Some((k, symbolic.parent[k])),
            Breakdown::Growth { pivot, row } => Some((pivot, row)),
            Breakdown::ZeroPivot(_) => None,
        };
        match moved {
            Some((from, to)) if delays < budget => {
                ordering::delay(&mut order, from, to);
                delays += 1;
            }
            _ => {
                let numeric = ldl::factorize_skipping(&b, &symbolic, tests);
                return finish(order, symbolic, numeric, delays);
            }
        }
    }
}

fn finish(order: Vec<usize>, symbolic: Symbolic, numeric: Numeric, delays: usize) -> Factor {
    let n = order.len();
    let negative = numeric.d.iter().filter(|&&d| d < 0.0).count();
    let rank = numeric.d.iter().filter(|d| d.is_finite()).count();
    Factor {
        order,
        symbolic,
        numeric,
        negative,
        rank,
        delays,
        scale: vec![1.0; n],
    }
}

impl Factor {
    /// Solves `A x = b` in place: `x = S (S A S)^{-1} S b`.
    pub fn solve(&self, x: &mut [f64]) {
        let mut w: Vec<f64> = self.order.iter().map(|&i| x[i] * self.scale[i]).collect();
        ldl::solve(
            &self.symbolic.lp,
            &self.numeric.li,
            &self.numeric.lx,
            &self.numeric.d,
            &mut w,
        );
        for (k, &i) in self.order.iter().enumerate() {
            x[i] = w[k] * self.scale[i];
        }
    }
}
