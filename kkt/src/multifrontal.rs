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

/// Largest front zeroed whole (one fill) rather than column by column.
const WHOLE_FILL: usize = 16;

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

/// Storage one factorisation leaves to the next: the dense front, the
/// stack of contribution blocks and the pivots (no allocation once a
/// pattern has been factorised).
#[derive(Debug, Default)]
pub struct Buffers {
    /// The current front, column-major.
    front: Vec<f64>,
    /// Global index of each row of the current front.
    index: Vec<usize>,
    /// Position of a global index in the current front (`usize::MAX`: none).
    local: Vec<usize>,
    /// Contribution blocks waiting for their parent, lower triangles packed
    /// by columns, children after their elder siblings.
    stack: Vec<f64>,
    /// Their rows.
    stack_rows: Vec<usize>,
    /// (start in `stack`, start in `stack_rows`, order, delayed rows) of each.
    frames: Vec<(usize, usize, usize, usize)>,
    /// Map of a contribution block's rows into the front.
    map: Vec<usize>,
    pivots: Vec<Pivot>,
    scratch: Scratch,
    position: Vec<usize>,
    /// The factor of the last call.
    pub blocks: Blocks,
}

impl Buffers {
    /// Bytes allocated (capacities).
    pub fn bytes(&self) -> usize {
        let w = std::mem::size_of::<usize>();
        let b = &self.blocks;
        8 * (self.front.capacity() + self.stack.capacity())
            + w * (self.index.capacity()
                + self.local.capacity()
                + self.stack_rows.capacity()
                + 4 * self.frames.capacity()
                + self.map.capacity()
                + self.position.capacity())
            + std::mem::size_of::<Pivot>() * self.pivots.capacity()
            + self.scratch.bytes()
            + w * (b.order.capacity() + b.lp.capacity() + b.li.capacity())
            + 8 * (b.lx.capacity() + b.diag.capacity() + b.off.capacity())
            + b.kind.capacity()
    }
}

/// Factorises the scaled values (`values[e]` for triplet e) on `tree`
/// into `b.blocks`, with `b`'s storage.
///
/// The supernodes are numbered in postorder, so the contribution blocks of
/// the children of S are the top of the stack when S is assembled.
pub fn factorize_into(tree: &Tree, values: &[f64], u: f64, tiny: f64, b: &mut Buffers) {
    let n = tree.order.len();
    b.local.clear();
    b.local.resize(n, usize::MAX);
    b.pivots.clear();
    b.scratch.entries.clear();
    b.stack.clear();
    b.stack_rows.clear();
    b.frames.clear();
    let mut delays = 0;
    for s in 0..tree.len() {
        let kids = b.frames.len() - tree.children[s].len();
        b.index.clear();
        for &(_, rows, _, delayed) in &b.frames[kids..] {
            b.index
                .extend_from_slice(&b.stack_rows[rows..rows + delayed]);
        }
        delays += b.index.len();
        b.index.extend(tree.first[s]..tree.first[s + 1]);
        let nfs = b.index.len();
        b.index.extend_from_slice(&tree.rows[s]);
        let m = b.index.len();
        for (p, &g) in b.index.iter().enumerate() {
            b.local[g] = p;
        }
        if b.front.len() < m * m {
            b.front.resize(m * m, 0.0);
        }
        if m <= WHOLE_FILL {
            b.front[..m * m].fill(0.0);
        } else {
            for j in 0..m {
                b.front[j * m + j..(j + 1) * m].fill(0.0);
            }
        }
        // A's entries (i, j), i >= j, of the front's columns: row i is one of
        // them or of struct(S), after j in the front (delayed rows are
        // earlier columns), so (local i, local j) is in the lower triangle.
        for j in tree.first[s]..tree.first[s + 1] {
            let column = &mut b.front[b.local[j] * m..(b.local[j] + 1) * m];
            let range = tree.lower.ptr[j]..tree.lower.ptr[j + 1];
            for (&i, &e) in tree.lower.row[range.clone()]
                .iter()
                .zip(&tree.lower.entry[range])
            {
                debug_assert!(b.local[i] >= b.local[j]);
                column[b.local[i]] += values[e];
            }
        }
        for &(vals, rows, order, _) in &b.frames[kids..] {
            b.map.clear();
            b.map
                .extend(b.stack_rows[rows..rows + order].iter().map(|&g| b.local[g]));
            extend_add(&mut b.front[..m * m], m, &b.stack[vals..], &b.map);
        }
        if let Some(&(vals, rows, _, _)) = b.frames.get(kids) {
            b.stack.truncate(vals);
            b.stack_rows.truncate(rows);
        }
        b.frames.truncate(kids);
        let root = tree.parent[s] == ROOT;
        let mut front = Front {
            m,
            f: &mut b.front[..m * m],
            index: &mut b.index,
        };
        let k = front.factorize(nfs, (u, tiny), root, &mut b.pivots, &mut b.scratch);
        if !root {
            b.frames
                .push((b.stack.len(), b.stack_rows.len(), m - k, nfs - k));
            front.push_contribution(k, &mut b.stack, &mut b.stack_rows);
        }
        for &g in b.index.iter() {
            b.local[g] = usize::MAX;
        }
    }
    assemble(tree, b, delays);
}

/// `F += C` for the packed lower triangle `cb` of a contribution block
/// whose row `i` is row `map[i]` of the front `f` (order `m`, lower
/// triangle).
///
/// `map` is increasing: a child's delayed rows lead its block and go, in
/// their order, to the parent's leading (delayed) rows, and its other rows
/// are increasing rows of the parent's own columns and structure, which
/// follow. So entry `(i, j)`, `i >= j`, of `C` goes to `(map[i], map[j])`
/// in `F`'s lower triangle.
fn extend_add(f: &mut [f64], m: usize, cb: &[f64], map: &[usize]) {
    debug_assert!(map.windows(2).all(|w| w[0] < w[1]));
    let mut src = cb;
    for (jc, &jf) in map.iter().enumerate() {
        let (col, rest) = src.split_at(map.len() - jc);
        let column = &mut f[jf * m..(jf + 1) * m];
        for (&v, &i_f) in col.iter().zip(&map[jc..]) {
            column[i_f] += v;
        }
        src = rest;
    }
}

/// The pivots, in elimination order, as `L` and `D` in pivot numbering,
/// into `b.blocks`.
fn assemble(tree: &Tree, b: &mut Buffers, delays: usize) {
    let n = tree.order.len();
    let (pivots, entries, pos) = (&b.pivots, &b.scratch.entries, &mut b.position);
    pos.clear();
    pos.resize(n, 0);
    let mut k = 0;
    for p in pivots {
        for &g in &p.index[..p.size.max(1)] {
            pos[g] = k;
            k += 1;
        }
    }
    let out = &mut b.blocks;
    out.order.clear();
    out.order.resize(n, 0);
    out.lp.clear();
    out.lp.push(0);
    out.li.clear();
    out.lx.clear();
    out.diag.clear();
    out.diag.resize(n, 0.0);
    out.off.clear();
    out.off.resize(n, 0.0);
    out.kind.clear();
    out.kind.resize(n, 1);
    out.negative = 0;
    out.rank = 0;
    out.two_by_two = 0;
    out.delays = delays;
    let mut k = 0;
    for p in pivots {
        let l = &entries[p.l.0..p.l.1];
        out.order[k] = tree.order[p.index[0]];
        out.diag[k] = p.d[0];
        match p.size {
            2 => {
                let det = p.d[0] * p.d[2] - p.d[1] * p.d[1];
                out.negative += if det < 0.0 {
                    1
                } else if p.d[0] < 0.0 {
                    2
                } else {
                    0
                };
                out.rank += 2;
                out.two_by_two += 1;
                out.order[k + 1] = tree.order[p.index[1]];
                out.diag[k + 1] = p.d[2];
                out.off[k] = p.d[1];
                out.kind[k] = 2;
                out.kind[k + 1] = 0;
                for second in [false, true] {
                    out.li.extend(l.iter().map(|e| pos[e.0]));
                    out.lx
                        .extend(l.iter().map(|e| if second { e.2 } else { e.1 }));
                    out.lp.push(out.li.len());
                }
                k += 2;
            }
            size => {
                out.negative += usize::from(p.d[0] < 0.0);
                out.rank += usize::from(size == 1);
                out.li.extend(l.iter().map(|e| pos[e.0]));
                out.lx.extend(l.iter().map(|e| e.1));
                out.lp.push(out.li.len());
                k += 1;
            }
        }
    }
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
            let range = lp[j].at()..lp[j + 1].at();
            for (&i, &l) in li[range.clone()].iter().zip(&lx[range]) {
                x[i.at()] -= l * xj;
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
        let range = lp[j].at()..lp[j + 1].at();
        let mut xj = x[j];
        for (&i, &l) in li[range.clone()].iter().zip(&lx[range]) {
            xj -= l * x[i.at()];
        }
        x[j] = xj;
    }
}
