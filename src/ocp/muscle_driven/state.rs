//! The muscle part of an NLP point: activations, excitations, reserves.
use super::layout::MuscleLayout;

/// Activations, excitations and reserves read from x.
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleState {
    /// a_n (N+1 rows of M).
    pub a: Vec<Vec<f64>>,
    /// e_n (N rows of M).
    pub e: Vec<Vec<f64>>,
    /// rho_n (N rows of d), zeros when reserves are off.
    pub rho: Vec<Vec<f64>>,
}

impl MuscleState {
    /// Reads the state from x.
    pub fn from_x(l: &MuscleLayout, x: &[f64]) -> Self {
        let a = (0..=l.intervals)
            .map(|n| (0..l.muscles).map(|m| x[l.activation(n, m)]).collect())
            .collect();
        let e = (0..l.intervals)
            .map(|n| (0..l.muscles).map(|m| x[l.excitation(n, m)]).collect())
            .collect();
        let rho = (0..l.intervals)
            .map(|n| {
                (0..l.dofs)
                    .map(|j| if l.reserves { x[l.reserve(n, j)] } else { 0.0 })
                    .collect()
            })
            .collect();
        MuscleState { a, e, rho }
    }

    /// Writes the state into x.
    pub fn to_x(&self, l: &MuscleLayout, x: &mut [f64]) {
        for (n, an) in self.a.iter().enumerate() {
            for (m, v) in an.iter().enumerate() {
                x[l.activation(n, m)] = *v;
            }
        }
        for (n, en) in self.e.iter().enumerate() {
            for (m, v) in en.iter().enumerate() {
                x[l.excitation(n, m)] = *v;
            }
        }
        if l.reserves {
            for (n, rn) in self.rho.iter().enumerate() {
                for (j, v) in rn.iter().enumerate() {
                    x[l.reserve(n, j)] = *v;
                }
            }
        }
    }
}
