//! Sparse matrices assembled from entries emitted in a fixed order.
//!
//! A transcription emits (row, column, value) entries, possibly repeated, in an order that
//! depends on the problem only. The first pass records the distinct positions and, for
//! every emission, its slot; later passes add each value to its slot without any lookup.
use std::collections::HashMap;

/// The structure of a sparse matrix and the slot of every emission.
#[derive(Clone, Debug, Default)]
pub struct Assembly {
    structure: Vec<(usize, usize)>,
    sequence: Vec<usize>,
}

/// Marks an emission that the matrix drops (the upper triangle of a symmetric one).
const DROPPED: usize = usize::MAX;

impl Assembly {
    /// Records the positions that `emit` produces; `lower` keeps only row >= column.
    pub fn record(lower: bool, emit: impl FnOnce(&mut dyn FnMut(usize, usize, f64))) -> Self {
        let mut index: HashMap<(usize, usize), usize> = HashMap::new();
        let mut a = Assembly::default();
        emit(&mut |r, c, _| {
            if lower && r < c {
                a.sequence.push(DROPPED);
                return;
            }
            let next = a.structure.len();
            let slot = *index.entry((r, c)).or_insert(next);
            if slot == next {
                a.structure.push((r, c));
            }
            a.sequence.push(slot);
        });
        a
    }

    /// The distinct positions, in first-emission order.
    pub fn structure(&self) -> &[(usize, usize)] {
        &self.structure
    }

    /// Sums the values that `emit` produces into `values` (one per position); false when
    /// the emissions do not match the recorded ones in number.
    pub fn fill(
        &self,
        values: &mut [f64],
        emit: impl FnOnce(&mut dyn FnMut(usize, usize, f64)),
    ) -> bool {
        values.fill(0.0);
        let mut k = 0;
        let mut ok = true;
        emit(&mut |_, _, v| {
            match self.sequence.get(k) {
                Some(&DROPPED) => {}
                Some(&slot) => values[slot] += v,
                None => ok = false,
            }
            k += 1;
        });
        ok && k == self.sequence.len()
    }
}
