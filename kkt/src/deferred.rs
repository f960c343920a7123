//! The updates of a front's columns by its 1x1 pivots, deferred until a
//! column is needed (left-looking) and then applied by register tiles.
//!
//! Eliminating the 1x1 pivot `d_k` of front column k subtracts
//! `l_ik f_jk` (`l_ik = f_ik / d_k`) from every entry `(i, j)`, `i >= j`,
//! of the rows and columns after it. A column is only read when the pivot
//! search reaches it, or when it leaves the front in the contribution block,
//! so the updates are kept and applied to a column when it is needed as
//!
//! `c_ij <- (...((c_ij - l_{i k_1} f_{j k_1}) - l_{i k_2} f_{j k_2}) ...)`
//!
//! over the deferred pivots `k_1, k_2, ...` in elimination order: every
//! product and every subtraction is one the eager (right-looking) update
//! rounds, in the same order, so the factor is the same to the bit. The
//! eager update skips a column whose `f_jk` is 0; here it is subtracted,
//! which changes nothing: `l_ik 0` is a zero (the `l` are finite, or the
//! eager order is kept), and `c - (+-0) = c` for every `c` but `-0`, which
//! no front entry is (they start at `+0` and only take sums and differences
//! of finite values, which are `-0` only when both operands are).
//!
//! The tiles are `R` rows by two columns, held in registers over all
//! pivots. They are aligned to the front's last row; the topmost tile may
//! start up to `R - 1` rows above row `j` (entries of the upper triangle,
//! which the front never reads; their `l` are zeros or entries above the
//! diagonal's rows, and what they compute is never used).
//! An eliminated pivot's column `f_{., k}` is not changed by later pivots
//! (row exchanges happen only with nothing deferred), so it is read from
//! the front when the updates are applied.

use std::ops::Range;

/// Rows of a tile (two SSE2 registers per column).
const R: usize = 4;

/// Smallest front whose updates are deferred (below it the eager update is
/// cheaper than the tiles' set-up).
pub const MIN_ORDER: usize = 8;

/// The deferred updates of one front: those of the consecutive 1x1 pivots
/// in front columns `first..first + count`.
#[derive(Debug, Default)]
pub struct Deferred {
    /// Front column of the first deferred pivot.
    first: usize,
    /// Number of deferred pivots.
    count: usize,
    /// Whether every `l` deferred is finite.
    finite: bool,
    /// Order of the front.
    m: usize,
    /// `l_ik` of each pivot for the front's rows `i = 0..m` (`m` values per
    /// pivot; those of the rows `i <= k` are not used).
    l: Vec<f64>,
}

impl Deferred {
    /// Bytes allocated (capacities).
    pub fn bytes(&self) -> usize {
        8 * self.l.capacity()
    }

    /// Whether a front of order `m` defers its updates.
    pub fn takes(m: usize) -> bool {
        m >= MIN_ORDER
    }

    /// Defers the update of the 1x1 pivot in front column `k` (the column
    /// after the last deferred one) of a front of order `m`: returns the
    /// slot for its `l_ik`, to be written in the rows `k + 1..m` (the rows
    /// above are read only by tiles reaching into the upper triangle).
    /// `finite`: whether those `l` are all finite.
    pub fn next(&mut self, k: usize, m: usize) -> &mut [f64] {
        if self.count == 0 {
            (self.first, self.finite, self.m) = (k, true, m);
        }
        debug_assert_eq!((k, m), (self.first + self.count, self.m));
        self.count += 1;
        let end = self.count * m;
        if self.l.len() < end {
            self.l.resize(end, 0.0);
        }
        &mut self.l[end - m..end]
    }

    /// Records that the `l` just written are not all finite (the updates
    /// are then applied in the eager order).
    pub fn not_finite(&mut self) {
        self.finite = false;
    }

    /// [`Deferred::next`] with the `l` of rows `k + 1..m` given.
    pub fn push(&mut self, k: usize, m: usize, l: &[f64]) {
        debug_assert_eq!(l.len(), m - k - 1);
        self.next(k, m)[k + 1..].copy_from_slice(l);
        if !l.iter().all(|x| x.is_finite()) {
            self.not_finite();
        }
    }

    /// Forgets the deferred updates (once every column that needs them has
    /// them).
    pub fn clear(&mut self) {
        self.count = 0;
    }

    /// Applies the deferred updates to the columns `cols` (rows `j..m` of
    /// each column j, all after the pivots) of the column-major front `f`
    /// (order `m`, lower triangle), keeping them for the other columns.
    pub fn apply(&self, f: &mut [f64], m: usize, cols: Range<usize>) {
        if self.count == 0 || cols.is_empty() {
            return;
        }
        if self.finite {
            self.tiles(f, m, cols);
        } else {
            self.apply_in_order(f, m, cols);
        }
    }

    /// [`Deferred::apply`] in the eager order (pivot by pivot, skipping the
    /// columns whose `f_jk` is 0): the reference the tiles are tested
    /// against, and the order kept for an `l` that is not finite.
    pub fn apply_in_order(&self, f: &mut [f64], m: usize, cols: Range<usize>) {
        if self.count == 0 || cols.is_empty() {
            return;
        }
        debug_assert!(cols.start >= self.first + self.count && cols.end <= m);
        let (head, tail) = f.split_at_mut(cols.start * m);
        let tail = &mut tail[..cols.len() * m];
        let pivots = self.first..self.first + self.count;
        for (k, lq) in pivots.zip(self.l.chunks_exact(m)) {
            let lq = &lq[..m];
            for (jj, col) in tail.chunks_exact_mut(m).enumerate() {
                let j = cols.start + jj;
                let fjk = head[j + k * m];
                if fjk == 0.0 {
                    continue;
                }
                for (c, &l) in col[j..].iter_mut().zip(&lq[j..]) {
                    *c -= l * fjk;
                }
            }
        }
    }

    /// The tiled update of the columns `cols`.
    fn tiles(&self, f: &mut [f64], m: usize, cols: Range<usize>) {
        debug_assert!(cols.start >= self.first + self.count && cols.end <= m);
        let (head, tail) = f.split_at_mut(cols.start * m);
        // fk[q m + j] is f_jk of the pivot in front column first + q.
        let fk = &head[self.first * m..];
        let mut j = cols.start;
        for pair in tail[..cols.len() * m].chunks_mut(2 * m) {
            let (c0, c1) = pair.split_at_mut(m);
            let tiles = (m - j).div_ceil(R);
            let mut t = m as isize - (R * tiles) as isize;
            if t < 0 {
                // Fewer rows above the last whole tile than a tile: one by one.
                let rows = j..(t + R as isize) as usize;
                self.rows(c0, rows.clone(), &fk[j..], m);
                if !c1.is_empty() {
                    self.rows(c1, rows, &fk[j + 1..], m);
                }
                t += R as isize;
            }
            let mut t = t as usize;
            if c1.is_empty() {
                // One column: tiles of 2 R rows, after one of R if their
                // number is odd.
                if !(m - t).is_multiple_of(2 * R) {
                    let rows: &mut [f64; R] = (&mut c0[t..t + R]).try_into().expect("R rows");
                    tile1(rows, (&self.l[t..], m, &fk[j..], m, self.count));
                    t += R;
                }
                while t < m {
                    let rows: &mut [f64; 2 * R] =
                        (&mut c0[t..t + 2 * R]).try_into().expect("2 R rows");
                    tile1(rows, (&self.l[t..], m, &fk[j..], m, self.count));
                    t += 2 * R;
                }
            }
            while t < m {
                let lf = (&self.l[t..], m, &fk[j..], m, self.count);
                let rows0: &mut [f64; R] = (&mut c0[t..t + R]).try_into().expect("R rows");
                let rows1: &mut [f64; R] = (&mut c1[t..t + R]).try_into().expect("R rows");
                tile2(rows0, rows1, lf);
                t += R;
            }
            j += 2;
        }
    }
}

impl Deferred {
    /// The update of the `rows` of one column `col`, whose `f_jk` of pivot
    /// q is `f[q m]`, row by row.
    fn rows(&self, col: &mut [f64], rows: Range<usize>, f: &[f64], m: usize) {
        for i in rows {
            let mut x = col[i];
            for q in 0..self.count {
                x -= self.l[q * m + i] * f[q * m];
            }
            col[i] = x;
        }
    }
}

/// `(l, l's stride, f, f's stride, pivots)`: the tile's `l_qr` is
/// `l[q stride_l + r]` and its `f_qc` is `f[q stride_f + c]`.
type Factors<'a> = (&'a [f64], usize, &'a [f64], usize, usize);

/// `c0_r -= l_qr f_q0`, `c1_r -= l_qr f_q1` over the pivots q in order.
#[inline(always)]
fn tile2(c0: &mut [f64; R], c1: &mut [f64; R], (l, sl, f, sf, count): Factors) {
    let (mut a0, mut a1) = (*c0, *c1);
    for q in 0..count {
        let lq: &[f64; R] = l[q * sl..q * sl + R].try_into().expect("R rows");
        let fq: &[f64; 2] = f[q * sf..q * sf + 2].try_into().expect("two columns");
        for r in 0..R {
            a0[r] -= lq[r] * fq[0];
            a1[r] -= lq[r] * fq[1];
        }
    }
    (*c0, *c1) = (a0, a1);
}

/// `c_r -= l_qr f_q` over the pivots q in order, for the `N` rows of one
/// column.
#[inline(always)]
fn tile1<const N: usize>(c: &mut [f64; N], (l, sl, f, sf, count): Factors) {
    let mut a = *c;
    for q in 0..count {
        let lq: &[f64; N] = l[q * sl..q * sl + N].try_into().expect("N rows");
        let fq = f[q * sf];
        for r in 0..N {
            a[r] -= lq[r] * fq;
        }
    }
    *c = a;
}
