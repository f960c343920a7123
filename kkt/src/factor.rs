//! The factorisation driver: equilibration, the assembly tree of the pivot
//! order and the multifrontal `L D L^T`, with the inertia of the result.
//!
//! For a symmetric `A` with `P S A S P^T = L D L^T` (`S` the
//! equilibration, `D` block diagonal), Sylvester's law of inertia gives the
//! inertia of `A` as that of `D`: MA27's INFO(15), the count Ipopt's
//! inertia correction compares with the number of constraints. Zero pivots
//! (rows whose entries in the root front's Schur complement are all below
//! the zero-pivot threshold) are skipped; their number is `n - rank`.

use std::cell::RefCell;

use crate::ldl::PivotTests;
use crate::multifrontal::{self, Blocks, Buffers};
use crate::pattern::Triplets;
use crate::scaling::{self, Scaling};
use crate::supernodes::Tree;

/// A factorisation `P S A S P^T = L D L^T`.
#[derive(Debug, Clone)]
pub struct Factor {
    /// `order[k]`: the original index of pivot k (as eliminated, delays included).
    pub order: Vec<usize>,
    /// `L` and `D` in pivot numbering.
    pub blocks: Blocks,
    /// Number of negative eigenvalues.
    pub negative: usize,
    /// Numerical rank (n minus the zero pivots).
    pub rank: usize,
    /// Number of rows delayed to a parent front (summed over fronts).
    pub delays: usize,
    /// The symmetric scaling `s`: the factor is that of `S A S`.
    pub scale: Vec<f64>,
}

/// Factorises `S A S` (triplets `t`, values `values`, `S` its
/// equilibration) on the assembly tree of `order`.
pub fn factorize(t: &Triplets, values: &[f64], order: Vec<usize>, tests: PivotTests) -> Factor {
    factorize_on(t, &Tree::new(t, &order), values, tests)
}

/// Factorises `S A S` on the assembly tree `tree` of the pattern `t`.
pub fn factorize_on(t: &Triplets, tree: &Tree, values: &[f64], tests: PivotTests) -> Factor {
    let mut storage = Storage::default();
    factorize_in(t, tree, values, tests, &mut storage);
    let Storage {
        factor: Buffers { blocks, .. },
        scaling: Scaling { s: scale, .. },
        ..
    } = storage;
    Factor {
        order: blocks.order.clone(),
        negative: blocks.negative,
        rank: blocks.rank,
        delays: blocks.delays,
        blocks,
        scale,
    }
}

/// The storage of a factorisation: the equilibration, the scaled values
/// and the multifrontal buffers; the result is `factor.blocks` with the
/// scaling `scaling.s`.
#[derive(Debug, Default)]
pub struct Storage {
    /// The equilibration `s`.
    pub scaling: Scaling,
    scaled: Vec<f64>,
    /// The multifrontal buffers and the factor.
    pub factor: Buffers,
}

thread_local! {
    static STORAGE: RefCell<Storage> = RefCell::new(Storage::default());
}

/// Largest storage a thread keeps after a call (64 MiB); a larger one, left
/// by a factorisation with large fronts, is freed, as every call freed its
/// storage before it was kept.
pub const KEPT_BYTES: usize = 64 << 20;

/// Runs `f` with this thread's factorisation storage (reused between
/// calls, so a repeated factorisation of one pattern allocates nothing),
/// keeping at most [`KEPT_BYTES`] of it.
pub fn with_storage<R>(f: impl FnOnce(&mut Storage) -> R) -> R {
    with_storage_kept(KEPT_BYTES, f)
}

/// [`with_storage`], keeping the storage after the call only if it holds at
/// most `max_bytes`.
/// A call made while the storage is borrowed (a nested call) or already
/// destroyed (a thread-local destructor) gets fresh storage.
pub fn with_storage_kept<R>(max_bytes: usize, f: impl FnOnce(&mut Storage) -> R) -> R {
    let mut f = Some(f);
    let kept = STORAGE.try_with(|s| {
        let mut storage = s.try_borrow_mut().ok()?;
        let r = f.take()?(&mut storage);
        if storage.bytes() > max_bytes {
            *storage = Storage::default();
        }
        Some(r)
    });
    match (kept, f) {
        (Ok(Some(r)), _) => r,
        (_, Some(f)) => f(&mut Storage::default()),
        (_, None) => unreachable!("`f` is taken only by a call that returns its result"),
    }
}

/// Bytes this thread's factorisation storage holds (0 while it is borrowed
/// or after it is destroyed).
pub fn kept_bytes() -> usize {
    STORAGE
        .try_with(|s| s.try_borrow().map_or(0, |st| st.bytes()))
        .unwrap_or(0)
}

impl Storage {
    /// Bytes allocated (capacities).
    pub fn bytes(&self) -> usize {
        self.scaling.bytes() + 8 * self.scaled.capacity() + self.factor.bytes()
    }
}

/// Factorises `S A S` on `tree` into `storage`.
pub fn factorize_in(
    t: &Triplets,
    tree: &Tree,
    values: &[f64],
    tests: PivotTests,
    storage: &mut Storage,
) {
    scaling::equilibrate_into(t, values, &mut storage.scaling);
    let amax = scaling::scaled_into(t, values, &storage.scaling.s, &mut storage.scaled);
    let tiny = tests.absolute.max(tests.relative * amax);
    multifrontal::factorize_into(tree, &storage.scaled, tests.u, tiny, &mut storage.factor);
}

impl Factor {
    /// Entries of `L`.
    pub fn lnz(&self) -> usize {
        self.blocks.li.len()
    }

    /// Solves `A x = b` in place: `x = S P^T (L D L^T)^{-1} P S b`.
    pub fn solve(&self, x: &mut [f64]) {
        let b = &self.blocks;
        let mut w: Vec<f64> = self.order.iter().map(|&i| x[i] * self.scale[i]).collect();
        multifrontal::solve(&b.lp, &b.li, &b.lx, (&b.diag, &b.off, &b.kind), &mut w);
        for (k, &i) in self.order.iter().enumerate() {
            x[i] = w[k] * self.scale[i];
        }
    }
}
