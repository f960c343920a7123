//! Symmetric equilibration (Ruiz 2001): `S A S` with `S = diag(s)` such that
//! every row of `S A S` has largest entry close to 1.
//!
//! Iterates `s_i <- s_i / sqrt(max_j |s_i a_ij s_j|)`; a row without
//! nonzeros keeps `s_i`. `S A S` has the inertia of `A` (Sylvester) and
//! `A^{-1} = S (S A S)^{-1} S`, so the pivot tests act on a matrix whose
//! scale no longer depends on the units of the variables and constraints.

use crate::pattern::Triplets;

/// Number of equilibration sweeps.
pub const SWEEPS: usize = 6;

/// The scaling vector `s` of `A` (triplets `t`, values `values`).
pub fn equilibrate(t: &Triplets, values: &[f64]) -> Vec<f64> {
    let entries: Vec<(usize, usize, f64)> = t
        .entries
        .iter()
        .zip(values)
        .filter_map(|(e, &a)| e.map(|(i, j)| (i, j, a.abs())))
        .filter(|&(_, _, a)| a.is_finite() && a > 0.0)
        .collect();
    let mut s = vec![1.0; t.n];
    let mut row_max = vec![0.0f64; t.n];
    for _ in 0..SWEEPS {
        row_max.fill(0.0);
        for &(i, j, a) in &entries {
            let v = s[i] * a * s[j];
            row_max[i] = row_max[i].max(v);
            row_max[j] = row_max[j].max(v);
        }
        for (si, &m) in s.iter_mut().zip(&row_max) {
            if m > 0.0 && m.is_finite() {
                *si /= m.sqrt();
            }
        }
    }
    s
}

/// The values of `S A S`.
pub fn scaled(t: &Triplets, values: &[f64], s: &[f64]) -> Vec<f64> {
    t.entries
        .iter()
        .zip(values)
        .map(|(e, &a)| match *e {
            Some((i, j)) => s[i] * a * s[j],
            None => 0.0,
        })
        .collect()
}
