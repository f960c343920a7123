//! Symmetric equilibration (Ruiz 2001): `S A S` with `S = diag(s)` such that
//! every row of `S A S` has largest entry close to 1.
//!
//! Iterates `s_i <- s_i / sqrt(max_j |s_i a_ij s_j|)`; a row without
//! nonzeros keeps `s_i`. `S A S` has the inertia of `A` (Sylvester) and
//! `A^{-1} = S (S A S)^{-1} S`, so the pivot tests act on a matrix whose
//! scale no longer depends on the units of the variables and constraints.

use crate::pattern::Triplets;

/// Number of equilibration sweeps.
pub const SWEEPS: usize = 2;

/// Storage of the equilibration, reused between calls.
#[derive(Debug, Default)]
pub struct Scaling {
    /// The scaling `s`.
    pub s: Vec<f64>,
    /// `|a_e|` of the entries in range (0 where not finite).
    magnitude: Vec<f64>,
    /// `[s_i, max_j |s_i a_ij s_j|]` of each row during a sweep.
    rows: Vec<[f64; 2]>,
}

impl Scaling {
    /// Bytes allocated (capacities).
    pub fn bytes(&self) -> usize {
        8 * (self.s.capacity() + self.magnitude.capacity() + 2 * self.rows.capacity())
    }
}

/// The scaling vector `s` of `A` (triplets `t`, values `values`) into
/// `out.s`. An entry that is zero or not finite changes no row maximum
/// (`s_i 0 s_j` is 0 or NaN, which the comparison ignores), as if it were
/// left out.
pub fn equilibrate_into(t: &Triplets, values: &[f64], out: &mut Scaling) {
    let Scaling { s, magnitude, rows } = out;
    rows.clear();
    rows.resize(t.n, [1.0, 0.0]);
    // The first sweep (s = 1, so s_i |a_ij| s_j = |a_ij| exactly) reads the
    // values and keeps their magnitudes for the others.
    // Every entry is written below: resizing keeps the storage unfilled.
    magnitude.resize(t.pairs.len(), 0.0);
    for ((&(i, j), &e), m) in t.pairs.iter().zip(&t.slots).zip(magnitude.iter_mut()) {
        let a = values[e as usize].abs();
        *m = if a.is_finite() { a } else { 0.0 };
        raise(rows, (i as usize, j as usize), *m);
    }
    rescale(rows);
    for _ in 1..SWEEPS {
        for r in rows.iter_mut() {
            r[1] = 0.0;
        }
        for (&(i, j), &a) in t.pairs.iter().zip(magnitude.iter()) {
            let (i, j) = (i as usize, j as usize);
            let v = rows[i][0] * a * rows[j][0];
            raise(rows, (i, j), v);
        }
        rescale(rows);
    }
    s.clear();
    s.extend(rows.iter().map(|r| r[0]));
}

/// Raises the running maxima of rows i and j to `v` (`v > max` is false
/// for NaN: the same as `max.max(v)`), without a branch on the comparison.
#[inline(always)]
fn raise(rows: &mut [[f64; 2]], (i, j): (usize, usize), v: f64) {
    let mi = rows[i][1];
    rows[i][1] = if v > mi { v } else { mi };
    let mj = rows[j][1];
    rows[j][1] = if v > mj { v } else { mj };
}

/// `s_i <- s_i / sqrt(max_j |s_i a_ij s_j|)` for the rows whose maximum is
/// positive and finite.
fn rescale(rows: &mut [[f64; 2]]) {
    for r in rows.iter_mut() {
        let m = r[1];
        if m > 0.0 && m < f64::INFINITY {
            r[0] /= m.sqrt();
        }
    }
}

/// The values of `S A S` into `out` (by triplet; the entries out of range
/// are left as they were, and never read); returns `max |s_i a_ij s_j|`.
pub fn scaled_into(t: &Triplets, values: &[f64], s: &[f64], out: &mut Vec<f64>) -> f64 {
    out.resize(t.entries.len(), 0.0);
    let mut amax = 0.0f64;
    for (&(i, j), &e) in t.pairs.iter().zip(&t.slots) {
        let v = s[i as usize] * values[e as usize] * s[j as usize];
        out[e as usize] = v;
        amax = amax.max(v.abs());
    }
    amax
}
