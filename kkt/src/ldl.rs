//! Up-looking sparse LDL^T with 1x1 pivots in a given order, with the two
//! pivot tests that decide whether the order is kept.
//!
//! Row k of `L` solves `L_{0:k,0:k} D y = b_{0:k,k}` over the reach of
//! column k in the elimination tree; then `l_kj = y_j / d_j` and
//! `d_k = b_kk - sum_j l_kj y_j` (Davis, "Algorithm 849: A concise sparse
//! Cholesky factorization package", 2005). A pivot `d_k` is rejected when
//! `|d_k| <= tiny_k` (zero pivot) and an entry when `|l_kj| > 1/u` (the
//! threshold test `|d_j| >= u max_k |b^{(j)}_kj|` of threshold pivoting);
//! the caller then delays that pivot and factorises again.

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

/// Why the numeric factorisation stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Breakdown {
    /// `d_k` is (numerically) zero.
    ZeroPivot(usize),
    /// `|l_kj| > 1/u`: pivot j is too small for row k.
    Growth {
        /// The pivot that failed the threshold test.
        pivot: usize,
        /// The row whose entry exceeded the bound.
        row: usize,
    },
}

/// `L` (strictly lower, by columns) and `D`.
#[derive(Debug, Clone)]
pub struct Numeric {
    /// Row index of each entry of `L`.
    pub li: Vec<usize>,
    /// Value of each entry of `L`.
    pub lx: Vec<f64>,
    /// The pivots.
    pub d: Vec<f64>,
}

/// Factorises `B = L D L^T` or reports the first breakdown.
pub fn factorize(b: &UpperCsc, s: &Symbolic, tests: PivotTests) -> Result<Numeric, Breakdown> {
    run(b, s, tests, false)
}

/// Factorises `B` with every zero pivot skipped (`d_k = +inf`, so that
/// row and column k drop out) and without the threshold test: the factor
/// of a rank-deficient matrix, whose finite pivots give its rank.
pub fn factorize_skipping(b: &UpperCsc, s: &Symbolic, tests: PivotTests) -> Numeric {
    match run(b, s, tests, true) {
        Ok(numeric) => numeric,
        // Skipping mode has no breakdown; keep a well-formed result anyway.
        Err(_) => Numeric {
            li: vec![0; s.lnz()],
            lx: vec![0.0; s.lnz()],
            d: vec![f64::INFINITY; b.ptr.len() - 1],
        },
    }
}

fn run(b: &UpperCsc, s: &Symbolic, tests: PivotTests, skip: bool) -> Result<Numeric, Breakdown> {
    let n = b.ptr.len() - 1;
    let lnz = s.lnz();
    let mut li = vec![0usize; lnz];
    let mut lx = vec![0.0; lnz];
    let mut d = vec![0.0; n];
    let mut y = vec![0.0; n];
    let mut pattern = vec![0usize; n];
    let mut flag = vec![0usize; n];
    let mut fill = vec![0usize; n];
    let bound = if tests.u > 0.0 {
        1.0 / tests.u
    } else {
        f64::INFINITY
    };
    for k in 0..n {
        let top = reach(b, s, k, &mut y, &mut pattern, &mut flag);
        let mut dk = y[k];
        y[k] = 0.0;
        for &i in &pattern[top..n] {
            let yi = y[i];
            y[i] = 0.0;
            let (start, end) = (s.lp[i], s.lp[i] + fill[i]);
            for p in start..end {
                y[li[p]] -= lx[p] * yi;
            }
            let lki = yi / d[i];
            if !skip && (lki.abs() > bound || lki.is_nan()) {
                return Err(Breakdown::Growth { pivot: i, row: k });
            }
            dk -= lki * yi;
            li[end] = k;
            lx[end] = lki;
            fill[i] += 1;
        }
        let tiny = tests.absolute.max(tests.relative * b.row_max[k]);
        if dk.abs() <= tiny || dk.is_nan() {
            if !skip {
                return Err(Breakdown::ZeroPivot(k));
            }
            dk = f64::INFINITY;
        }
        d[k] = dk;
    }
    Ok(Numeric { li, lx, d })
}

/// Scatters column k of `B` into `y` and returns `top` such that
/// `pattern[top..n]` is the reach of row k in topological order.
fn reach(
    b: &UpperCsc,
    s: &Symbolic,
    k: usize,
    y: &mut [f64],
    pattern: &mut [usize],
    flag: &mut [usize],
) -> usize {
    let n = y.len();
    let mut top = n;
    flag[k] = k;
    for p in b.ptr[k]..b.ptr[k + 1] {
        let mut i = b.row[p];
        y[i] += b.val[p];
        let mut len = 0;
        while i != k && flag[i] != k {
            pattern[len] = i;
            len += 1;
            flag[i] = k;
            i = s.parent[i];
        }
        while len > 0 {
            top -= 1;
            len -= 1;
            pattern[top] = pattern[len];
        }
    }
    top
}

/// Solves `L D L^T x = b` in place (pivot numbering).
///
/// `lp`, `li`, `lx` hold `L` by columns, `d` the pivots.
pub fn solve(lp: &[usize], li: &[usize], lx: &[f64], d: &[f64], x: &mut [f64]) {
    let n = d.len();
    for j in 0..n {
        let xj = x[j];
        for p in lp[j]..lp[j + 1] {
            x[li[p]] -= lx[p] * xj;
        }
    }
    for (xj, dj) in x.iter_mut().zip(d) {
        *xj /= dj;
    }
    for j in (0..n).rev() {
        let mut xj = x[j];
        for p in lp[j]..lp[j + 1] {
            xj -= lx[p] * x[li[p]];
        }
        x[j] = xj;
    }
}
