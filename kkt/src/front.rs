//! Partial LDL^T of one dense frontal matrix with threshold pivoting by
//! 1x1 and 2x2 pivots (Duff and Reid's MA27 tests).
//!
//! The front `F` (order m, column-major, only the lower triangle `i >= j`
//! is kept up to date) has its first `nfs`
//! rows fully summed. Pivots are chosen among them: a 1x1 pivot `f_cc` is
//! accepted when `|f_cc| >= u max_{i != c} |f_ic|`; otherwise a 2x2 pivot
//! `P = [f_cc f_cr; f_rc f_rr]` with `r` the largest entry of column c in
//! the fully summed part is accepted when
//! `|P^{-1}| [max_{i != c,r} |f_ic|, max_{i != c,r} |f_ir|]^T <= [1/u, 1/u]^T`
//! (the growth of every entry of `L` is then at most 1/u). After each pivot
//! the Schur complement `F_22 - F_21 P^{-1} F_12` replaces the remaining
//! rows. Fully summed rows that find no acceptable pivot are *delayed*:
//! they leave the front in its contribution block and become fully summed
//! in the parent. In a root front (no parent) the test is dropped (`u =
//! 0`) and rows whose remaining entries are all below the zero-pivot
//! threshold are zero pivots: the matrix is rank deficient.

use crate::deferred::Deferred;

/// One pivot block: the rows (global numbering) of `L`'s columns and `D`.
#[derive(Debug, Clone)]
pub struct Pivot {
    /// Global index of each pivot row (1 or 2).
    pub index: [usize; 2],
    /// 1 or 2 (0: a zero pivot, skipped).
    pub size: usize,
    /// `D`: `[d11, d21, d22]`.
    pub d: [f64; 3],
    /// `L`'s entries below the block, (global row, l_1, l_2), are
    /// `entries[l.0..l.1]` of the factorisation's list.
    pub l: (usize, usize),
}

/// Buffers shared by the fronts of one factorisation.
#[derive(Debug, Default)]
pub struct Scratch {
    /// `L`'s entries of every pivot: (global row, l_1, l_2).
    pub entries: Vec<(usize, f64, f64)>,
    l1: Vec<f64>,
    l2: Vec<f64>,
    /// The updates not yet applied.
    deferred: Deferred,
}

impl Scratch {
    /// Bytes allocated (capacities).
    pub fn bytes(&self) -> usize {
        std::mem::size_of::<(usize, f64, f64)>() * self.entries.capacity()
            + 8 * (self.l1.capacity() + self.l2.capacity())
            + self.deferred.bytes()
    }
}

/// A dense frontal matrix (borrowed storage) with the global index of each row.
pub struct Front<'a> {
    /// Order.
    pub m: usize,
    /// Column-major entries, `m * m`; only the lower triangle is read.
    pub f: &'a mut [f64],
    /// Global index of each row.
    pub index: &'a mut [usize],
}

impl Front<'_> {
    /// Entry (i, j) of the symmetric front, read from the lower triangle.
    #[inline]
    fn at(&self, i: usize, j: usize) -> f64 {
        if i >= j {
            self.f[i + j * self.m]
        } else {
            self.f[j + i * self.m]
        }
    }

    /// Swaps rows and columns p and q of the symmetric front (lower
    /// triangle only, as LAPACK's `dsyswapr`).
    fn swap(&mut self, p: usize, q: usize) {
        if p == q {
            return;
        }
        let (p, q) = (p.min(q), p.max(q));
        let m = self.m;
        for j in 0..p {
            self.f.swap(p + j * m, q + j * m);
        }
        for j in p + 1..q {
            self.f.swap(j + p * m, q + j * m);
        }
        for i in q + 1..m {
            self.f.swap(i + p * m, i + q * m);
        }
        self.f.swap(p + p * m, q + q * m);
        self.index.swap(p, q);
    }

    /// `max |f_ic|` over the rows `i >= k` other than `c` and `skip`.
    fn colmax(&self, k: usize, c: usize, skip: usize) -> f64 {
        let m = self.m;
        let mut best = 0.0f64;
        for i in k..c {
            if i != skip {
                best = best.max(self.f[c + i * m].abs());
            }
        }
        let below = &self.f[c * m + c + 1..(c + 1) * m];
        if skip > c && skip < m {
            let at = skip - c - 1;
            best.max(absmax(&below[..at])).max(absmax(&below[at + 1..]))
        } else {
            best.max(absmax(below))
        }
    }

    /// The row `r` in `k..nfs`, `r != c`, with the largest `|f_rc|`.
    fn best_partner(&self, k: usize, nfs: usize, c: usize) -> Option<usize> {
        (k..nfs)
            .filter(|&r| r != c)
            .max_by(|&a, &b| self.at(a, c).abs().total_cmp(&self.at(b, c).abs()))
    }

    /// Whether `f_cc` passes as a 1x1 pivot at step k: `|f_cc| > tiny` and
    /// `|f_cc| >= u max_{i >= k, i != c} |f_ic|`.
    fn passes_1x1(&self, k: usize, c: usize, u: f64, tiny: f64) -> bool {
        let acc = self.at(c, c).abs();
        acc > tiny && acc >= u * self.colmax(k, c, usize::MAX)
    }

    /// The pivot (1x1 `(c, c)` or 2x2 `(c, r)`) chosen at step k, if one
    /// passes the threshold `u` and the zero-pivot threshold `tiny`.
    fn choose(&self, k: usize, nfs: usize, u: f64, tiny: f64) -> Option<(usize, Option<usize>)> {
        for c in k..nfs {
            if self.passes_1x1(k, c, u, tiny) {
                return Some((c, None));
            }
            let Some(r) = self.best_partner(k, nfs, c) else {
                continue;
            };
            let (a, b, d) = (self.at(c, c), self.at(r, c), self.at(r, r));
            let det = a * d - b * b;
            if b.abs() <= tiny || det.abs() <= tiny * b.abs() || !det.is_finite() {
                continue;
            }
            let (mc, mr) = (self.colmax(k, c, r), self.colmax(k, r, c));
            let bound = if u > 0.0 {
                det.abs() / u
            } else {
                f64::INFINITY
            };
            if d.abs() * mc + b.abs() * mr <= bound && b.abs() * mc + a.abs() * mr <= bound {
                return Some((c, Some(r)));
            }
        }
        None
    }

    /// Eliminates the 1x1 pivot at k; returns it. The columns after it are
    /// updated now, or later if `lazy` ([`Deferred`]).
    fn eliminate1(&mut self, k: usize, lazy: bool, scratch: &mut Scratch) -> Pivot {
        let m = self.m;
        let d = self.at(k, k);
        let start = scratch.entries.len();
        let column = &self.f[k * m..(k + 1) * m];
        if lazy {
            let lk = scratch.deferred.next(k, m);
            let mut finite = true;
            for i in k + 1..m {
                let li = column[i] / d;
                lk[i] = li;
                finite &= li.is_finite();
                if li != 0.0 {
                    scratch.entries.push((self.index[i], li, 0.0));
                }
            }
            if !finite {
                scratch.deferred.not_finite();
            }
        } else {
            let lk = &mut scratch.l1;
            if lk.len() < m {
                lk.resize(m, 0.0);
            }
            for i in k + 1..m {
                let li = column[i] / d;
                lk[i] = li;
                if li != 0.0 {
                    scratch.entries.push((self.index[i], li, 0.0));
                }
            }
            let (head, tail) = self.f.split_at_mut((k + 1) * m);
            let fk = &head[k * m..];
            for (jj, col) in tail.chunks_exact_mut(m).enumerate() {
                let j = k + 1 + jj;
                let fjk = fk[j];
                if fjk == 0.0 {
                    continue;
                }
                subtract_scaled(&mut col[j..], &lk[j..m], fjk);
            }
        }
        Pivot {
            index: [self.index[k], usize::MAX],
            size: 1,
            d: [d, 0.0, 0.0],
            l: (start, scratch.entries.len()),
        }
    }

    /// Eliminates the 2x2 pivot at (k, k + 1) (with no update deferred);
    /// returns it.
    fn eliminate2(&mut self, k: usize, scratch: &mut Scratch) -> Pivot {
        let m = self.m;
        let (a, b, c) = (self.at(k, k), self.at(k + 1, k), self.at(k + 1, k + 1));
        let det = a * c - b * b;
        let start = scratch.entries.len();
        let (l1, l2) = (&mut scratch.l1, &mut scratch.l2);
        if l1.len() < m {
            l1.resize(m, 0.0);
        }
        if l2.len() < m {
            l2.resize(m, 0.0);
        }
        for i in k + 2..m {
            let (x, y) = (self.f[i + k * m], self.f[i + (k + 1) * m]);
            l1[i] = (c * x - b * y) / det;
            l2[i] = (a * y - b * x) / det;
            if x != 0.0 || y != 0.0 {
                scratch.entries.push((self.index[i], l1[i], l2[i]));
            }
        }
        let (head, tail) = self.f.split_at_mut((k + 2) * m);
        let (fk, fk1) = (&head[k * m..(k + 1) * m], &head[(k + 1) * m..]);
        for (jj, col) in tail.chunks_exact_mut(m).enumerate() {
            let j = k + 2 + jj;
            let (x, y) = (fk[j], fk1[j]);
            if x == 0.0 && y == 0.0 {
                continue;
            }
            for ((c, &p), &q) in col[j..].iter_mut().zip(&l1[j..m]).zip(&l2[j..m]) {
                *c -= p * x + q * y;
            }
        }
        Pivot {
            index: [self.index[k], self.index[k + 1]],
            size: 2,
            d: [a, b, c],
            l: (start, scratch.entries.len()),
        }
    }

    /// Eliminates as many of the first `nfs` rows as pass the tests
    /// (threshold `u`, zero-pivot threshold `tiny`), appends the pivots to
    /// `pivots` and returns the number `k` of rows eliminated; the rows
    /// `k..m` left (delayed rows first) are the contribution block. A root
    /// front (`root`) eliminates every row, zero pivots included.
    pub fn factorize(
        &mut self,
        nfs: usize,
        (u, tiny): (f64, f64),
        root: bool,
        pivots: &mut Vec<Pivot>,
        scratch: &mut Scratch,
    ) -> usize {
        let m = self.m;
        let lazy = Deferred::takes(m);
        let mut k = 0;
        while k < nfs {
            // Lazily: column k gets the deferred updates and is taken if it
            // passes (the search's first candidate); otherwise every column
            // gets them, and the search runs on the updated front.
            let mut choice = None;
            if lazy {
                scratch.deferred.apply(self.f, m, k..k + 1);
                if self.passes_1x1(k, k, u, tiny) {
                    choice = Some((k, None));
                } else {
                    scratch.deferred.apply(self.f, m, k + 1..m);
                    scratch.deferred.clear();
                }
            }
            let choice = choice.or_else(|| {
                self.choose(k, nfs, u, tiny)
                    .or_else(|| root.then(|| self.choose(k, nfs, 0.0, tiny)).flatten())
            });
            match choice {
                Some((c, None)) => {
                    self.swap(k, c);
                    pivots.push(self.eliminate1(k, lazy, scratch));
                    k += 1;
                }
                Some((c, Some(r))) => {
                    self.swap(k, c);
                    let r = if r == k { c } else { r };
                    self.swap(k + 1, r);
                    pivots.push(self.eliminate2(k, scratch));
                    k += 2;
                }
                None if root => {
                    for i in k..nfs {
                        pivots.push(Pivot {
                            index: [self.index[i], usize::MAX],
                            size: 0,
                            d: [f64::INFINITY, 0.0, 0.0],
                            l: (0, 0),
                        });
                    }
                    k = nfs;
                }
                None => break,
            }
        }
        scratch.deferred.apply(self.f, m, k..m);
        scratch.deferred.clear();
        k
    }

    /// Appends the contribution block (rows and columns `k..m`, lower
    /// triangle packed by columns) to `values` and its rows to `rows`.
    pub fn push_contribution(&self, k: usize, values: &mut Vec<f64>, rows: &mut Vec<usize>) {
        let m = self.m;
        for j in k..m {
            values.extend_from_slice(&self.f[j * m + j..(j + 1) * m]);
        }
        rows.extend_from_slice(&self.index[k..]);
    }
}

/// `c_i <- c_i - l_i f` (`c` and `l` of one length), four rows at a time.
#[inline]
fn subtract_scaled(c: &mut [f64], l: &[f64], f: f64) {
    debug_assert_eq!(c.len(), l.len());
    let mut cs = c.chunks_exact_mut(4);
    let mut ls = l.chunks_exact(4);
    for (c4, l4) in (&mut cs).zip(&mut ls) {
        for r in 0..4 {
            c4[r] -= l4[r] * f;
        }
    }
    for (c, &l) in cs.into_remainder().iter_mut().zip(ls.remainder()) {
        *c -= l * f;
    }
}

/// `max |x_i|` (0 for no entries; NaN entries are ignored, as by
/// `f64::max`), by four running maxima (the maximum does not depend on the
/// order).
fn absmax(x: &[f64]) -> f64 {
    let mut lanes = [0.0f64; 4];
    let mut chunks = x.chunks_exact(4);
    for c in &mut chunks {
        for r in 0..4 {
            let a = c[r].abs();
            if a > lanes[r] {
                lanes[r] = a;
            }
        }
    }
    for &v in chunks.remainder() {
        let a = v.abs();
        if a > lanes[0] {
            lanes[0] = a;
        }
    }
    lanes[0].max(lanes[1]).max(lanes[2].max(lanes[3]))
}
