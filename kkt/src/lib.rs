//! dmocc's KKT solver: a multifrontal symmetric indefinite LDL^T behind HSL
//! MA27's calling sequence, so that Debian's Ipopt 3.11 (built with the HSL
//! loader) uses it as `linear_solver = ma27`.
//!
//! - [`ordering`]: AMD pivot order on the pattern of `A + A^T`;
//! - [`ldl`]: elimination tree and column counts, the pivot tests' thresholds;
//! - [`supernodes`]: the postordered assembly tree of supernodes (fronts);
//! - [`plan`]: the analyses of the last patterns, kept between calls;
//! - [`scaling`]: symmetric equilibration `S A S`;
//! - [`front`]: partial LDL^T of a dense front, 1x1 and 2x2 threshold pivots;
//! - [`multifrontal`]: the fronts in tree order, delayed pivots, the solve;
//! - [`factor`]: equilibration + multifrontal, rank and inertia;
//! - [`ma27`] and [`ffi`]: MA27ID/AD/BD/CD on slices and as C entry points;
//! - [`workspace`]: the factor kept in MA27's own `A` and `IW` arrays.
//!
//! The member `kkt/hsl` builds `libhsl.so`, which exports the entry points
//! under MA27's symbol names for any program that loads HSL at run time.

pub mod deferred;
pub mod factor;
pub mod ffi;
pub mod front;
pub mod ldl;
pub mod ma27;
pub mod multifrontal;
pub mod ordering;
pub mod pattern;
pub mod plan;
pub mod scaling;
pub mod supernodes;
pub mod workspace;

pub use factor::Factor;
pub use pattern::Triplets;

/// Factorises the symmetric matrix given by 0-based triplets (either
/// triangle, duplicates summed) with pivot threshold `u` and returns the
/// factor with its inertia; a convenience for tests and tools.
pub fn factorize_triplets(
    n: usize,
    rows: &[usize],
    cols: &[usize],
    values: &[f64],
    u: f64,
) -> Factor {
    let irn: Vec<i32> = rows.iter().map(|&i| i as i32 + 1).collect();
    let icn: Vec<i32> = cols.iter().map(|&j| j as i32 + 1).collect();
    let t = Triplets::new(n, &irn, &icn);
    let order = ordering::amd_order(&t);
    let tests = ldl::PivotTests {
        u: u.clamp(0.0, 0.5),
        absolute: 0.0,
        relative: 64.0 * f64::EPSILON,
    };
    factor::factorize(&t, values, order, tests)
}
