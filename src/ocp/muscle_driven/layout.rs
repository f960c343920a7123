//! Where the muscle variables and rows sit: after the torque transcription's.
//!
//! Variables: the torque transcription's (u_n, tau_n), then a_n (n = 0..N, M each), e_n
//! (n = 0..N-1, M each), then rho_n (n = 0..N-1, d each) when reserves are on.
//! Rows: the torque transcription's, then the torque rows tau_n - sum_m r_m F_m - rho_n = 0
//! (N rows of d), the activation rows (N rows of M), the initial rows a_0 - e_0 = 0 (M).

/// Offsets of the appended variables and rows.
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleLayout {
    /// Degrees of freedom d.
    pub dofs: usize,
    /// Intervals N.
    pub intervals: usize,
    /// Muscles M.
    pub muscles: usize,
    /// Variables of the torque transcription.
    pub base_variables: usize,
    /// Rows of the torque transcription.
    pub base_rows: usize,
    /// Whether reserves are variables.
    pub reserves: bool,
}

impl MuscleLayout {
    /// Index of a_{n,m}.
    pub fn activation(&self, n: usize, m: usize) -> usize {
        self.base_variables + n * self.muscles + m
    }

    /// Index of e_{n,m}.
    pub fn excitation(&self, n: usize, m: usize) -> usize {
        self.base_variables + (self.intervals + 1) * self.muscles + n * self.muscles + m
    }

    /// Index of rho_{n,j} (reserves on).
    pub fn reserve(&self, n: usize, j: usize) -> usize {
        self.base_variables + (2 * self.intervals + 1) * self.muscles + n * self.dofs + j
    }

    /// Number of variables.
    pub fn variables(&self) -> usize {
        self.base_variables
            + (2 * self.intervals + 1) * self.muscles
            + if self.reserves {
                self.intervals * self.dofs
            } else {
                0
            }
    }

    /// Row of the torque row (n, j).
    pub fn torque_row(&self, n: usize, j: usize) -> usize {
        self.base_rows + n * self.dofs + j
    }

    /// Row of the activation row (n, m).
    pub fn activation_row(&self, n: usize, m: usize) -> usize {
        self.base_rows + self.intervals * self.dofs + n * self.muscles + m
    }

    /// Row of a_{0,m} - e_{0,m} = 0.
    pub fn initial_row(&self, m: usize) -> usize {
        self.base_rows + self.intervals * (self.dofs + self.muscles) + m
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.base_rows + self.intervals * (self.dofs + self.muscles) + self.muscles
    }
}
