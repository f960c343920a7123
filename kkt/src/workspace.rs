//! The factor stored in MA27's own arrays, so that the calls keep no state:
//! `IW = [MAGIC, n, lnz, negative, rank, Lp (n + 1), Li (lnz), order (n),
//! kind (n)]` and `A = [D (n), OFF (n), S (n), Lx (lnz)]` (OFF the
//! subdiagonal of `D`'s 2x2 blocks, kind 1 / 2 / 0 for a 1x1 block, the
//! first and the second row of a 2x2 block, S the equilibration), all
//! indices 0-based.
//!
//! Ipopt sizes `A` and `IW` from INFO(5) and INFO(6) of the analysis and
//! grows them when the factorisation returns IFLAG = -4 (LA too small) or
//! -3 (LIW too small) with the needed length in INFO(2).

use crate::multifrontal::{self, Blocks};

/// Marks an `IW` written by this library ("KKT2").
pub const MAGIC: i32 = 0x4b4b_5432;
/// Entries of `IW` before `Lp`: MAGIC, n, lnz, negative, rank.
pub const HEADER: usize = 5;

/// Length of `A` needed for a factor with `lnz` entries of `L`.
pub fn la_needed(n: usize, lnz: usize) -> usize {
    3 * n + lnz
}

/// Length of `IW` needed for a factor with `lnz` entries of `L`.
pub fn liw_needed(n: usize, lnz: usize) -> usize {
    HEADER + (n + 1) + lnz + 2 * n
}

/// Writes the factor `b` of `S A S` (`scale` = `S`) into `a` and `iw`
/// (both long enough).
pub fn store(b: &Blocks, scale: &[f64], a: &mut [f64], iw: &mut [i32]) {
    let n = b.order.len();
    let lnz = b.li.len();
    iw[0] = MAGIC;
    iw[1] = n as i32;
    iw[2] = lnz as i32;
    iw[3] = b.negative as i32;
    iw[4] = b.rank as i32;
    let (lp, rest) = iw[HEADER..].split_at_mut(n + 1);
    let (li, rest) = rest.split_at_mut(lnz);
    let (order, rest) = rest.split_at_mut(n);
    for (dst, &src) in lp.iter_mut().zip(&b.lp) {
        *dst = src as i32;
    }
    for (dst, &src) in li.iter_mut().zip(&b.li) {
        *dst = src as i32;
    }
    for (dst, &src) in order.iter_mut().zip(&b.order) {
        *dst = src as i32;
    }
    for (dst, &src) in rest[..n].iter_mut().zip(&b.kind) {
        *dst = i32::from(src);
    }
    a[..n].copy_from_slice(&b.diag);
    a[n..2 * n].copy_from_slice(&b.off);
    a[2 * n..3 * n].copy_from_slice(scale);
    a[3 * n..3 * n + lnz].copy_from_slice(&b.lx);
}

/// A view of a stored factor.
pub struct Stored<'a> {
    lp: &'a [i32],
    li: &'a [i32],
    order: &'a [i32],
    kind: &'a [i32],
    diag: &'a [f64],
    off: &'a [f64],
    scale: &'a [f64],
    lx: &'a [f64],
}

/// Reads back a factor written by [`store`] for order `n`; `None` if the
/// arrays do not hold one.
pub fn load<'a>(n: usize, a: &'a [f64], iw: &'a [i32]) -> Option<Stored<'a>> {
    if iw.len() < HEADER || iw[0] != MAGIC || iw[1] != n as i32 || iw[2] < 0 {
        return None;
    }
    let lnz = iw[2] as usize;
    if iw.len() < liw_needed(n, lnz) || a.len() < la_needed(n, lnz) {
        return None;
    }
    let lp = &iw[HEADER..HEADER + n + 1];
    let li = &iw[HEADER + n + 1..HEADER + n + 1 + lnz];
    let order = &iw[HEADER + n + 1 + lnz..HEADER + n + 1 + lnz + n];
    let kind = &iw[HEADER + 2 * n + 1 + lnz..HEADER + 3 * n + 1 + lnz];
    let valid = lp.windows(2).all(|w| w[0] <= w[1])
        && lp[0] == 0
        && lp[n] as usize == lnz
        && indices_below(li, n)
        && indices_below(order, n)
        && kind.iter().all(|&k| (0..=2).contains(&k));
    valid.then(|| Stored {
        lp,
        li,
        order,
        kind,
        diag: &a[..n],
        off: &a[n..2 * n],
        scale: &a[2 * n..3 * n],
        lx: &a[3 * n..3 * n + lnz],
    })
}

/// Whether every index is in `0..n` (as `u32`, a negative index is at
/// least 2^31; the fold has no early exit, so it runs by SIMD lanes).
fn indices_below(idx: &[i32], n: usize) -> bool {
    let n = u32::try_from(n).unwrap_or(u32::MAX);
    idx.iter().fold(true, |ok, &i| ok & ((i as u32) < n))
}

impl Stored<'_> {
    /// Solves `A x = rhs` in place, with `w` (n entries) as workspace:
    /// `w = P S rhs`, `w = L^{-T} D^{-1} L^{-1} w`, `rhs = S P^T w`.
    pub fn solve(&self, rhs: &mut [f64], w: &mut [f64]) {
        for (wk, &i) in w.iter_mut().zip(self.order) {
            *wk = rhs[i as usize] * self.scale[i as usize];
        }
        multifrontal::solve(
            self.lp,
            self.li,
            self.lx,
            (self.diag, self.off, self.kind),
            w,
        );
        for (wk, &i) in w.iter().zip(self.order) {
            rhs[i as usize] = wk * self.scale[i as usize];
        }
    }
}
