//! The deferred (left-looking), tiled updates of a front's columns
//! (`dmocc_kkt::deferred`) against the eager order they replace: every
//! entry of the front's lower triangle the same to the bit, for one column
//! or many, fronts of every order modulo the tile height (shorter than a
//! tile included), pivots with exact zeros in their columns (which the
//! eager update skips and the tiles subtract), and an upper triangle
//! holding NaN and infinities (which the tiles may touch but must not mix
//! into the lower triangle).

use dmocc_kkt::deferred::Deferred;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::ops::Range;

/// A column-major front of order `m`: random lower triangle with about a
/// fifth of its entries exactly zero, and an upper triangle of NaN and
/// infinities.
fn front(m: usize, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let mut f = vec![0.0; m * m];
    for j in 0..m {
        for i in 0..m {
            f[i + j * m] = if i < j {
                [f64::NAN, f64::INFINITY, -f64::INFINITY][(i + j) % 3]
            } else if rng.random_bool(0.2) {
                0.0
            } else {
                rng.random_range(-2.0..2.0)
            };
        }
    }
    f
}

/// The lower triangle's bits, column by column.
fn lower_bits(f: &[f64], m: usize) -> Vec<u64> {
    (0..m)
        .flat_map(|j| (j..m).map(move |i| f[i + j * m].to_bits()))
        .collect()
}

/// Defers `count` pivots from front column `first` with random `l` (some
/// exactly zero, one non-finite if `poison`), applies them to the columns
/// `cols` by `apply` and by `apply_in_order`, and returns both fronts'
/// lower triangles.
fn both_orders(
    (m, first, count, cols): (usize, usize, usize, Range<usize>),
    poison: bool,
    rng: &mut ChaCha8Rng,
) -> (Vec<u64>, Vec<u64>) {
    let f = front(m, rng);
    let ls: Vec<Vec<f64>> = (0..count)
        .map(|q| {
            (first + q + 1..m)
                .map(|i| match (poison, q, i - first - q) {
                    (true, 1, 5) => f64::INFINITY,
                    _ if rng.random_bool(0.1) => 0.0,
                    _ => rng.random_range(-1.5..1.5),
                })
                .collect()
        })
        .collect();
    let run = |in_order: bool| {
        let mut g = f.clone();
        let mut d = Deferred::default();
        for (q, l) in ls.iter().enumerate() {
            d.push(first + q, m, l);
        }
        if in_order {
            d.apply_in_order(&mut g, m, cols.clone());
        } else {
            d.apply(&mut g, m, cols.clone());
        }
        lower_bits(&g, m)
    };
    (run(false), run(true))
}

#[test]
fn tiles_give_the_eager_updates_to_the_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let mut cases = 0;
    for m in 1..40 {
        for count in [1, 2, 3, 5, 9, 17] {
            for first in [0, 1, 2, 6] {
                let next = first + count;
                if next >= m {
                    continue;
                }
                // The next column alone (the pivot search), the rest of the
                // fully summed columns, and every column after the pivots.
                for cols in [next..next + 1, next + 1..m, next..m, (next + m) / 2..m] {
                    let (tiles, eager) =
                        both_orders((m, first, count, cols.clone()), false, &mut rng);
                    assert_eq!(
                        tiles, eager,
                        "m {m}, pivots {first}..{next}, columns {cols:?}"
                    );
                    cases += 1;
                }
            }
        }
    }
    assert!(cases > 1500, "{cases} cases");
}

#[test]
fn a_non_finite_l_falls_back_to_the_eager_order() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for m in [12, 15] {
        let (tiles, eager) = both_orders((m, 2, 4, 6..m), true, &mut rng);
        assert_eq!(tiles, eager, "m {m}");
        // The infinity reached the block (the comparison is not vacuous).
        assert!(tiles.iter().any(|&b| !f64::from_bits(b).is_finite()));
    }
}
