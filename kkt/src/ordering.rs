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
