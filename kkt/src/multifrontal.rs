//! The multifrontal factorisation `P A P^T = L D L^T` with `D` block
//! diagonal (1x1 and 2x2 blocks) and delayed pivots (Duff and Reid 1983,
//! the method of MA27).
//!
//! Supernodes are processed children first. The front of supernode S holds
//! the rows delayed by its children, its own columns (together the fully
//! summed rows) and the rows of `struct(S)`; it is assembled from `A`'s
//! entries in S's columns and the children's contribution blocks
//! (extend-add), partially factorised by [`crate::front`], and its
//! contribution block (delayed rows included) is passed to the parent. The
//! final pivot order is the order in which pivots were eliminated.
//!
//! Inertia (Sylvester): the number of negative eigenvalues of `A` is that
//! of `D`, i.e. `#{1x1 blocks d < 0} + #{2x2 blocks with det < 0} +
//! 2 #{2x2 blocks with det > 0 and d11 < 0}`.

use crate::front::{Front, Pivot, Scratch};
use crate::ldl::ROOT;
use crate::supernodes::Tree;

/// The factor in pivot numbering.
#[derive(Debug, Clone, Default)]
pub struct Blocks {
    /// `order[k]`: the original index of pivot k.
    pub order: Vec<usize>,
    /// Column pointers of `L` (strictly lower, pivot numbering), n + 1.
    pub lp: Vec<usize>,
    /// Row (pivot numbering) of each entry of `L`.
    pub li: Vec<usize>,
    /// Value of each entry of `L`.
    pub lx: Vec<f64>,
    /// Diagonal of `D` (`+inf` for a skipped zero pivot).
    pub diag: Vec<f64>,
    /// `D(k + 1, k)` for the first row of a 2x2 block, else 0.
    pub off: Vec<f64>,
    /// 1 (1x1), 2 (first row of a 2x2), 0 (second row of a 2x2).
    pub kind: Vec<u8>,
    /// Number of negative eigenvalues of `D`.
    pub negative: usize,
    /// Number of pivots that are not zero pivots.
    pub rank: usize,
    /// Number of 2x2 blocks.
    pub two_by_two: usize,
    /// Number of rows delayed (summed over fronts).
    pub delays: usize,
}

/// Factorises the scaled values (`values[e]` for triplet e) on `tree`.
pub fn factorize(tree: &Tree, values: &[f64], u: f64, tiny: f64) -> Blocks {
    let n = tree.order.len();
    let mut cbs: Vec<Option<(Front, usize)>> = Vec::new();
    cbs.resize_with(tree.len(), || None);
    let mut local = vec![usize::MAX; n];
    let mut pivots: Vec<Pivot> = Vec::with_capacity(n);
    let mut scratch = Scratch::default();
    let mut delays = 0;
    for s in 0..tree.len() {
        let kids: Vec<(Front, usize)> = tree.children[s]
            .iter()
            .filter_map(|&c| cbs[c].take())
            .collect();
        let mut index = Vec::new();
        for (cb, delayed) in &kids {
            index.extend_from_slice(&cb.index[..*delayed]);
        }
        delays += index.len();
        index.extend(tree.first[s]..tree.first[s + 1]);
        let nfs = index.len();
        index.extend_from_slice(&tree.rows[s]);
        for (p, &g) in index.iter().enumerate() {
            local[g] = p;
        }
        let mut front = Front::new(index);
        for j in tree.first[s]..tree.first[s + 1] {
            for p in tree.lower.ptr[j]..tree.lower.ptr[j + 1] {
                let v = values[tree.lower.entry[p]];
                front.add(local[tree.lower.row[p]], local[j], v);
            }
        }
        for (cb, _) in &kids {
            extend_add(&mut front, cb, &local);
        }
        let root = tree.parent[s] == ROOT;
        let k = front.factorize(nfs, (u, tiny), root, &mut pivots, &mut scratch);
        if !root {
            cbs[s] = Some((front.contribution(k), nfs - k));
        }
        for &g in &front.index {
            local[g] = usize::MAX;
        }
    }
    assemble(tree, &pivots, &scratch.entries, delays)
}

/// `F += C` on the rows of `C` (extend-add; lower triangles, whose
/// orientation the row map may flip).
fn extend_add(front: &mut Front, cb: &Front, local: &[usize]) {
    let map: Vec<usize> = cb.index.iter().map(|&g| local[g]).collect();
    let m = front.m;
    for (jc, &jf) in map.iter().enumerate() {
        let src = &cb.f[jc * cb.m..(jc + 1) * cb.m];
        for (ic, &v) in src.iter().enumerate().skip(jc) {
            let i_f = map[ic];
            let (r, c) = (i_f.max(jf), i_f.min(jf));
            front.f[r + c * m] += v;
        }
    }
}

/// The pivots, in elimination order, as `L` and `D` in pivot numbering.
fn assemble(tree: &Tree, pivots: &[Pivot], entries: &[(usize, f64, f64)], delays: usize) -> Blocks {
    let n = tree.order.len();
    let mut pos = vec![0usize; n];
    let mut k = 0;
    for p in pivots {
        for &g in &p.index[..p.size.max(1)] {
            pos[g] = k;
            k += 1;
        }
    }
    let mut b = Blocks {
        order: vec![0; n],
        lp: vec![0],
        diag: vec![0.0; n],
        off: vec![0.0; n],
        kind: vec![1; n],
        delays,
        ..Blocks::default()
    };
    b.li.reserve(2 * entries.len());
    b.lx.reserve(2 * entries.len());
    let mut k = 0;
    for p in pivots {
        let l = &entries[p.l.0..p.l.1];
        b.order[k] = tree.order[p.index[0]];
        b.diag[k] = p.d[0];
        match p.size {
            2 => {
                let det = p.d[0] * p.d[2] - p.d[1] * p.d[1];
                b.negative += if det < 0.0 {
                    1
                } else if p.d[0] < 0.0 {
                    2
                } else {
                    0
                };
                b.rank += 2;
                b.two_by_two += 1;
                b.order[k + 1] = tree.order[p.index[1]];
                b.diag[k + 1] = p.d[2];
                b.off[k] = p.d[1];
                b.kind[k] = 2;
                b.kind[k + 1] = 0;
                for &(g, l1, _) in l {
                    b.li.push(pos[g]);
                    b.lx.push(l1);
                }
                b.lp.push(b.li.len());
                for &(g, _, l2) in l {
                    b.li.push(pos[g]);
                    b.lx.push(l2);
                }
                b.lp.push(b.li.len());
                k += 2;
            }
            size => {
                b.negative += usize::from(p.d[0] < 0.0);
                b.rank += usize::from(size == 1);
                for &(g, l1, _) in l {
                    b.li.push(pos[g]);
                    b.lx.push(l1);
                }
                b.lp.push(b.li.len());
                k += 1;
            }
        }
    }
    b
}

/// An index stored as `usize` (in memory) or `i32` (in MA27's `IW`).
pub trait Index: Copy {
    /// The index as `usize`.
    fn at(self) -> usize;
}

impl Index for usize {
    #[inline]
    fn at(self) -> usize {
        self
    }
}

impl Index for u8 {
    #[inline]
    fn at(self) -> usize {
        self as usize
    }
}

impl Index for i32 {
    #[inline]
    fn at(self) -> usize {
        self as usize
    }
}

/// `D`'s diagonal, 2x2 subdiagonal and block kinds (see [`Blocks`]).
pub type DiagonalBlocks<'a, K> = (&'a [f64], &'a [f64], &'a [K]);

/// Solves `L D L^T x = b` in place (pivot numbering): forward substitution
/// with `L` by columns, the 1x1 and 2x2 blocks of `D`, backward with `L^T`.
pub fn solve<I: Index, K: Index>(
    lp: &[I],
    li: &[I],
    lx: &[f64],
    d: DiagonalBlocks<K>,
    x: &mut [f64],
) {
    let (diag, off, kind) = d;
    let n = diag.len();
    for j in 0..n {
        let xj = x[j];
        if xj != 0.0 {
            for p in lp[j].at()..lp[j + 1].at() {
                x[li[p].at()] -= lx[p] * xj;
            }
        }
    }
    let mut k = 0;
    while k < n {
        if kind[k].at() == 2 && k + 1 < n {
            let (a, b, c) = (diag[k], off[k], diag[k + 1]);
            let det = a * c - b * b;
            let (y, z) = (x[k], x[k + 1]);
            x[k] = (c * y - b * z) / det;
            x[k + 1] = (a * z - b * y) / det;
            k += 2;
        } else {
            x[k] /= diag[k];
            k += 1;
        }
    }
    for j in (0..n).rev() {
        let mut xj = x[j];
        for p in lp[j].at()..lp[j + 1].at() {
            xj -= lx[p] * x[li[p].at()];
        }
        x[j] = xj;
    }
}
