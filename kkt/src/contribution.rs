//! The update of a front's contribution block by the front's 1x1 pivots,
//! deferred until the block leaves the front and then applied by
//! register tiles.
//!
//! Eliminating the 1x1 pivot `d_k` of front column k subtracts
//! `l_ik f_jk` (`l_ik = f_ik / d_k`) from every entry `(i, j)`, `i >= j`,
//! of the rows and columns after it. The fully summed columns need this at
//! once (the next pivot is chosen among them), but the contribution block
//! `C` (rows and columns `nfs..m`) is only read when it leaves the front.
//! So its updates are kept and applied at the end as
//!
//! `c_ij <- (...((c_ij - l_{i k_1} f_{j k_1}) - l_{i k_2} f_{j k_2}) ...)`
//!
//! over the deferred pivots `k_1, k_2, ...` in elimination order: every
//! product and every subtraction is one the eager update rounds, in the
//! same order, so the block is the same to the bit. The eager update skips
//! a column whose `f_jk` is 0; here it is subtracted, which changes nothing:
//! `l_ik 0` is a zero (the `l` are finite, or the front falls back to the
//! eager order), and `c - (+-0) = c` for every `c` but `-0`, which no front
//! entry is (they start at `+0` and only take sums and differences of
//! finite values, which are `-0` only when both operands are).
//!
//! The tiles are `R` rows by two columns, held in registers over all
//! pivots. They are aligned to the block's last row; the topmost tile may
//! start up to `R - 1` rows above row `j` or row `nfs` (entries of the upper
//! triangle, which the front never reads; their `l` are zeros).
//! An eliminated pivot's column `f_{., k}` is not changed by later pivots
//! (row exchanges only touch fully summed rows), so it is read from the
//! front when the updates are applied.

/// Rows of a tile (two SSE2 registers per column).
const R: usize = 4;

/// Fewest contribution rows for which the deferred tiles pay (below it the
/// eager update is cheaper than the padding and the tiles' set-up).
pub const MIN_ROWS: usize = 8;

/// The deferred updates of one front: those of the consecutive 1x1 pivots
/// in front columns `first..first + count` (a 2x2 pivot applies them
/// before its own update).
#[derive(Debug, Default)]
pub struct Deferred {
    /// Front column of the first deferred pivot.
    first: usize,
    /// Number of deferred pivots.
    count: usize,
    /// Whether every `l` deferred is finite.
    finite: bool,
    /// For each pivot: zeros for the rows above the contribution block that
    /// its top tile covers, then `l_ik` for its rows `i = nfs..m`.
    l: Vec<f64>,
}

impl Deferred {
    /// Bytes allocated (capacities).
    pub fn bytes(&self) -> usize {
        8 * self.l.capacity()
    }

    /// Whether the contribution block of a front of order `m` with `nfs`
    /// fully summed rows is updated by tiles: it has at least [`MIN_ROWS`]
    /// rows, and the padding of its top tiles stays in the fully summed rows.
    pub fn takes(m: usize, nfs: usize) -> bool {
        m - nfs >= MIN_ROWS && nfs >= Self::pad(m - nfs)
    }

    /// Rows of padding above the contribution block for `width` rows.
    fn pad(width: usize) -> usize {
        (R - width % R) % R
    }

    /// Defers the update of the 1x1 pivot in front column `k` (the column
    /// after the last deferred one), whose `L` entries in the contribution
    /// rows are `l`.
    pub fn push(&mut self, k: usize, l: &[f64]) {
        if self.count == 0 {
            (self.first, self.finite) = (k, true);
        }
        debug_assert_eq!(k, self.first + self.count);
        self.count += 1;
        self.finite &= l.iter().fold(true, |all, x| all & x.is_finite());
        self.l.resize(self.l.len() + Self::pad(l.len()), 0.0);
        self.l.extend_from_slice(l);
    }

    /// Applies the deferred updates to the contribution block (rows and
    /// columns `nfs..m` of the column-major front `f` of order `m`, lower
    /// triangle) and forgets them.
    pub fn apply(&mut self, f: &mut [f64], m: usize, nfs: usize) {
        if self.count == 0 {
            return;
        }
        let pad = Self::pad(m - nfs);
        if self.finite && nfs >= pad {
            self.tiles(f, m, (nfs, nfs - pad));
        } else {
            self.in_order(f, m, nfs);
        }
        self.count = 0;
        self.l.clear();
    }

    /// [`Deferred::apply`] in the eager order (pivot by pivot, skipping the
    /// columns whose `f_jk` is 0): the reference the tiles are tested
    /// against.
    pub fn apply_in_order(&mut self, f: &mut [f64], m: usize, nfs: usize) {
        if self.count > 0 {
            self.in_order(f, m, nfs);
        }
        self.count = 0;
        self.l.clear();
    }

    /// The tiled update; row `top` (`nfs` minus the padding) is row 0 of
    /// each pivot's `l`.
    fn tiles(&self, f: &mut [f64], m: usize, (nfs, top): (usize, usize)) {
        let stride = m - top;
        let (head, tail) = f.split_at_mut(nfs * m);
        // f_jk of the first pivot (front column `self.first`) for j = 0.
        let fk = &head[self.first * m..];
        let mut j = nfs;
        for pair in tail.chunks_mut(2 * m) {
            let (c0, c1) = pair.split_at_mut(m);
            let mut t = top + (j - top) / R * R;
            while t < m {
                let lf = (&self.l[t - top..], stride, &fk[j..], m, self.count);
                let rows0: &mut [f64; R] = (&mut c0[t..t + R]).try_into().expect("R rows");
                if c1.is_empty() {
                    tile1(rows0, lf);
                } else {
                    let rows1: &mut [f64; R] = (&mut c1[t..t + R]).try_into().expect("R rows");
                    tile2(rows0, rows1, lf);
                }
                t += R;
            }
            j += 2;
        }
    }

    /// The eager order (pivot by pivot, skipping a column whose `f_jk` is
    /// 0), for fronts the tiles cannot take.
    fn in_order(&self, f: &mut [f64], m: usize, nfs: usize) {
        let width = m - nfs;
        let stride = width + Self::pad(width);
        let (head, tail) = f.split_at_mut(nfs * m);
        let pivots = self.first..self.first + self.count;
        for (k, lq) in pivots.zip(self.l.chunks_exact(stride)) {
            let lq = &lq[stride - width..];
            for (jj, col) in tail.chunks_exact_mut(m).enumerate() {
                let fjk = head[nfs + jj + k * m];
                if fjk == 0.0 {
                    continue;
                }
                for (c, &l) in col[nfs + jj..].iter_mut().zip(&lq[jj..]) {
                    *c -= l * fjk;
                }
            }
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

/// [`tile2`] for one column.
#[inline(always)]
fn tile1(c0: &mut [f64; R], (l, sl, f, sf, count): Factors) {
    let mut a0 = *c0;
    for q in 0..count {
        let lq: &[f64; R] = l[q * sl..q * sl + R].try_into().expect("R rows");
        let fq = f[q * sf];
        for r in 0..R {
            a0[r] -= lq[r] * fq;
        }
    }
    *c0 = a0;
}
