//! The elimination tree and the column counts of `L` for an ordered
//! pattern (Liu's algorithm: row k of `L` is the reach of column k of the
//! upper triangle in the tree), and the thresholds of the pivot tests.

use crate::pattern::UpperCsc;

/// Elimination tree and column counts of `L` for the pattern of `B`.
#[derive(Debug, Clone)]
pub struct Symbolic {
    /// `parent[j]`: the first row below j with `l_ij != 0` (`usize::MAX`: a root).
    pub parent: Vec<usize>,
    /// Column pointers of `L` (strictly lower part), n + 1 entries.
    pub lp: Vec<usize>,
}

/// No parent: a root of the elimination tree.
pub const ROOT: usize = usize::MAX;

impl Symbolic {
    /// The elimination tree and the column counts (Liu's algorithm).
    pub fn new(b: &UpperCsc) -> Symbolic {
        let n = b.ptr.len() - 1;
        let mut parent = vec![ROOT; n];
        let mut flag = vec![0usize; n];
        let mut count = vec![0usize; n];
        for k in 0..n {
            flag[k] = k;
            for &r in &b.row[b.ptr[k]..b.ptr[k + 1]] {
                let mut i = r;
                while i < k && flag[i] != k {
                    if parent[i] == ROOT {
                        parent[i] = k;
                    }
                    count[i] += 1;
                    flag[i] = k;
                    i = parent[i];
                }
            }
        }
        let mut lp = Vec::with_capacity(n + 1);
        lp.push(0);
        for k in 0..n {
            lp.push(lp[k] + count[k]);
        }
        Symbolic { parent, lp }
    }

    /// Number of entries of the strictly lower part of `L`.
    pub fn lnz(&self) -> usize {
        *self.lp.last().unwrap_or(&0)
    }
}

/// Thresholds of the pivot tests.
#[derive(Debug, Clone, Copy)]
pub struct PivotTests {
    /// `u` of the threshold test: `|l_kj| <= 1/u` (MA27's CNTL(1)).
    pub u: f64,
    /// Absolute zero-pivot threshold (MA27's CNTL(3)).
    pub absolute: f64,
    /// Relative zero-pivot threshold: `|d_k| <= relative * max_j |a_kj|`.
    pub relative: f64,
}
