//! The factor stored in MA27's own arrays, so that the calls keep no state:
//! `IW = [MAGIC, n, lnz, negative, rank, Lp (n + 1), Li (lnz), order (n)]`
//! and `A = [D (n), S (n), Lx (lnz)]` (S the equilibration), all indices
//! 0-based.
//!
//! Ipopt sizes `A` and `IW` from INFO(5) and INFO(6) of the analysis and
//! grows them when the factorisation returns IFLAG = -4 (LA too small) or
//! -3 (LIW too small) with the needed length in INFO(2).

use crate::factor::Factor;

/// Marks an `IW` written by this library ("KKT1").
pub const MAGIC: i32 = 0x4b4b_5431;
const HEADER: usize = 5;

/// Length of `A` needed for a factor with `lnz` entries of `L`.
pub fn la_needed(n: usize, lnz: usize) -> usize {
    2 * n + lnz
}

/// Length of `IW` needed for a factor with `lnz` entries of `L`.
pub fn liw_needed(n: usize, lnz: usize) -> usize {
    HEADER + (n + 1) + lnz + n
}

/// Writes the factor into `a` and `iw` (both long enough).
pub fn store(f: &Factor, a: &mut [f64], iw: &mut [i32]) {
    let n = f.order.len();
    let lnz = f.symbolic.lnz();
    iw[0] = MAGIC;
    iw[1] = n as i32;
    iw[2] = lnz as i32;
    iw[3] = f.negative as i32;
    iw[4] = f.rank as i32;
    let (lp, rest) = iw[HEADER..].split_at_mut(n + 1);
    let (li, rest) = rest.split_at_mut(lnz);
    for (dst, &src) in lp.iter_mut().zip(&f.symbolic.lp) {
        *dst = src as i32;
    }
    for (dst, &src) in li.iter_mut().zip(&f.numeric.li) {
        *dst = src as i32;
    }
    for (dst, &src) in rest[..n].iter_mut().zip(&f.order) {
        *dst = src as i32;
    }
    a[..n].copy_from_slice(&f.numeric.d);
    a[n..2 * n].copy_from_slice(&f.scale);
    a[2 * n..2 * n + lnz].copy_from_slice(&f.numeric.lx);
}

/// A view of a stored factor.
pub struct Stored<'a> {
    lp: &'a [i32],
    li: &'a [i32],
    order: &'a [i32],
    d: &'a [f64],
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
    let valid = lp.windows(2).all(|w| w[0] <= w[1])
        && lp[0] == 0
        && lp[n] as usize == lnz
        && li.iter().all(|&i| i >= 0 && (i as usize) < n)
        && order.iter().all(|&i| i >= 0 && (i as usize) < n);
    valid.then(|| Stored {
        lp,
        li,
        order,
        d: &a[..n],
        scale: &a[n..2 * n],
        lx: &a[2 * n..2 * n + lnz],
    })
}

impl Stored<'_> {
    /// Solves `A x = rhs` in place, with `w` (n entries) as workspace:
    /// `w = P S rhs`, `w = L^{-T} D^{-1} L^{-1} w`, `rhs = S P^T w`.
    pub fn solve(&self, rhs: &mut [f64], w: &mut [f64]) {
        let n = self.d.len();
        for (wk, &i) in w.iter_mut().zip(self.order) {
            *wk = rhs[i as usize] * self.scale[i as usize];
        }
        for j in 0..n {
            let wj = w[j];
            for p in self.lp[j] as usize..self.lp[j + 1] as usize {
                w[self.li[p] as usize] -= self.lx[p] * wj;
            }
        }
        for (wj, dj) in w.iter_mut().zip(self.d) {
            *wj /= dj;
        }
        for j in (0..n).rev() {
            let mut wj = w[j];
            for p in self.lp[j] as usize..self.lp[j + 1] as usize {
                wj -= self.lx[p] * w[self.li[p] as usize];
            }
            w[j] = wj;
        }
        for (wk, &i) in w.iter().zip(self.order) {
            rhs[i as usize] = wk * self.scale[i as usize];
        }
    }
}
