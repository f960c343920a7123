//! The deferred, tiled update of a front's contribution block
//! (`dmocc_kkt::contribution`) against the eager order it replaces: every
//! entry of the front's lower triangle the same to the bit, for contribution
//! blocks of every width modulo the tile height, pivots with exact zeros in
//! their columns (which the eager update skips and the tiles subtract), and
//! an upper triangle holding NaN and infinities (which the tiles may touch
//! but must not mix into the lower triangle).

use dmocc_kkt::contribution::{Deferred, MIN_ROWS};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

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
/// exactly zero, one non-finite if `poison`), applies them by `apply` and
/// by `apply_in_order`, and returns both fronts' lower triangles.
fn both_orders(
    (m, nfs, first, count): (usize, usize, usize, usize),
    poison: bool,
    rng: &mut ChaCha8Rng,
) -> (Vec<u64>, Vec<u64>) {
    let f = front(m, rng);
    let width = m - nfs;
    let ls: Vec<Vec<f64>> = (0..count)
        .map(|q| {
            (0..width)
                .map(|i| match (poison, q, i) {
                    (true, 1, 2) => f64::INFINITY,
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
            d.push(first + q, l);
        }
        if in_order {
            d.apply_in_order(&mut g, m, nfs);
        } else {
            d.apply(&mut g, m, nfs);
        }
        lower_bits(&g, m)
    };
    (run(false), run(true))
}

#[test]
fn tiles_give_the_eager_updates_to_the_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let mut tiled = 0;
    for width in MIN_ROWS..MIN_ROWS + 13 {
        for nfs in [3, 4, 5, 8, 13] {
            for count in [1, 2, 3, nfs] {
                let m = nfs + width;
                let first = nfs - count;
                let (tiles, eager) = both_orders((m, nfs, first, count), false, &mut rng);
                assert_eq!(tiles, eager, "m {m}, nfs {nfs}, pivots {first}..{nfs}");
                tiled += usize::from(Deferred::takes(m, nfs));
            }
        }
    }
    // Every width modulo the tile height was tiled, not only the fallback.
    assert!(tiled >= 200, "{tiled} fronts tiled");
}

#[test]
fn a_non_finite_l_falls_back_to_the_eager_order() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for width in [MIN_ROWS, MIN_ROWS + 3] {
        let (m, nfs) = (6 + width, 6);
        let (tiles, eager) = both_orders((m, nfs, 2, 4), true, &mut rng);
        assert_eq!(tiles, eager, "m {m}");
        // The infinity reached the block (the comparison is not vacuous).
        assert!(tiles.iter().any(|&b| !f64::from_bits(b).is_finite()));
    }
}
