//! Fill-reducing pivot order: approximate minimum degree (faer's AMD) on the
//! pattern of `A + A^T`.
//!
//! On the KKT matrix of a transcribed optimal control problem the pattern
//! is block-banded in time (node n couples only to nodes n - 1 and n + 1),
//! and minimum degree eliminates such a band from its ends and from the
//! inside of each block, so the factor keeps the band's profile instead of
//! filling the Jacobian's coupling of all nodes.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::amd;
use faer::sparse::SymbolicSparseColMatRef;

use crate::pattern::Triplets;

/// The AMD order: `order[k]` is the original index of the k-th pivot.
/// Falls back to the identity if AMD reports an error (it cannot for a
/// valid pattern).
pub fn amd_order(t: &Triplets) -> Vec<usize> {
    let n = t.n;
    let (ptr, idx) = t.symmetric_pattern();
    let mut perm = vec![0usize; n];
    let mut perm_inv = vec![0usize; n];
    let a = SymbolicSparseColMatRef::new_checked(n, n, &ptr, None, &idx);
    let mut buf = MemBuffer::new(amd::order_scratch::<usize>(n, idx.len()));
    let stack = MemStack::new(&mut buf);
    match amd::order(&mut perm, &mut perm_inv, a, amd::Control::default(), stack) {
        Ok(_) => perm,
        Err(_) => (0..n).collect(),
    }
}

/// The inverse of a permutation: `inverse[order[k]] = k`.
pub fn inverse(order: &[usize]) -> Vec<usize> {
    let mut inv = vec![0usize; order.len()];
    for (k, &i) in order.iter().enumerate() {
        inv[i] = k;
    }
    inv
}

/// Moves the pivot at position `from` to just after position `to`
/// (`from < to`), shifting the pivots in between one place forward.
pub fn delay(order: &mut [usize], from: usize, to: usize) {
    debug_assert!(from < to && to < order.len());
    order[from..=to].rotate_left(1);
}

/// Moves each pivot with a (relatively) small diagonal, `|a_ii| <= ratio *
/// max_j |a_ij|`, that comes before all of its neighbours to just after
/// the first of them: a zero (2,2) block entry of a KKT matrix then meets
/// the Schur complement `-sum_j a_ij^2 / d_j` of an eliminated neighbour
/// instead of a zero. One pass over the entries; the other pivots keep
/// their relative order.
pub fn defer_small_diagonals(t: &Triplets, values: &[f64], order: &mut [usize], ratio: f64) {
    let n = t.n;
    let pos = inverse(order);
    let mut diag = vec![0.0f64; n];
    let mut row_max = vec![0.0f64; n];
    let mut first = vec![usize::MAX; n];
    for (e, &a) in t.entries.iter().zip(values) {
        let Some((i, j)) = *e else { continue };
        if i == j {
            diag[i] += a;
        } else if a != 0.0 {
            first[i] = first[i].min(pos[j]);
            first[j] = first[j].min(pos[i]);
        }
        row_max[i] = row_max[i].max(a.abs());
        row_max[j] = row_max[j].max(a.abs());
    }
    let key = |i: usize| {
        let small = diag[i].abs() <= ratio * row_max[i];
        if small && first[i] != usize::MAX && first[i] > pos[i] {
            2 * first[i] + 1
        } else {
            2 * pos[i]
        }
    };
    order.sort_by_key(|&i| (key(i), pos[i]));
}
