//! The symmetric pattern and values of a matrix given as MA27 triplets.
//!
//! MA27 takes the entries `(IRN(k), ICN(k), A(k))`, 1-based, of either
//! triangle; duplicates are summed and entries out of range are ignored
//! (and counted). [`Triplets`] checks them once; [`upper_csc`] assembles
//! the permuted upper triangle `B = (P A P^T)_{i <= j}` column by column.

/// The checked entries of a symmetric matrix of order `n`.
#[derive(Debug, Clone)]
pub struct Triplets {
    /// Order of the matrix.
    pub n: usize,
    /// 0-based (row, column) of each entry, `None` if out of range.
    pub entries: Vec<Option<(usize, usize)>>,
    /// Number of entries out of range (MA27's INFO(2) with IFLAG = 1).
    pub out_of_range: usize,
    /// (row, column) of the entries in range, in input order.
    pub pairs: Vec<(u32, u32)>,
    /// The triplet each of `pairs` comes from.
    pub slots: Vec<u32>,
}

impl Triplets {
    /// Reads the 1-based index pairs; a pair with an index outside `1..=n`
    /// is kept as `None` (MA27 ignores it).
    pub fn new(n: usize, irn: &[i32], icn: &[i32]) -> Triplets {
        let mut out_of_range = 0;
        let entries = irn
            .iter()
            .zip(icn)
            .map(|(&i, &j)| {
                let ok = |x: i32| x >= 1 && (x as i64) <= n as i64;
                if ok(i) && ok(j) {
                    Some((i as usize - 1, j as usize - 1))
                } else {
                    out_of_range += 1;
                    None
                }
            })
            .collect::<Vec<_>>();
        let (pairs, slots) = entries
            .iter()
            .enumerate()
            .filter_map(|(e, ij)| ij.map(|(i, j)| ((i as u32, j as u32), e as u32)))
            .unzip();
        Triplets {
            n,
            entries,
            out_of_range,
            pairs,
            slots,
        }
    }

    /// The off-diagonal pattern of `A + A^T` in compressed columns, sorted,
    /// without duplicates (the input of the AMD ordering).
    pub fn symmetric_pattern(&self) -> (Vec<usize>, Vec<usize>) {
        let n = self.n;
        let mut cols: Vec<Vec<usize>> = vec![Vec::new(); n];
        for &(i, j) in self.entries.iter().flatten() {
            if i != j {
                cols[j].push(i);
                cols[i].push(j);
            }
        }
        let mut ptr = Vec::with_capacity(n + 1);
        let mut idx = Vec::new();
        ptr.push(0);
        for c in &mut cols {
            c.sort_unstable();
            c.dedup();
            idx.extend_from_slice(c);
            ptr.push(idx.len());
        }
        (ptr, idx)
    }
}

/// The upper triangle of `P A P^T` in compressed columns: `ptr` (n + 1),
/// `row`, `val`; duplicates are kept (the factorisation sums them).
#[derive(Debug, Clone)]
pub struct UpperCsc {
    /// Column pointers.
    pub ptr: Vec<usize>,
    /// Row index (new numbering) of each entry, `<=` its column.
    pub row: Vec<usize>,
    /// Value of each entry.
    pub val: Vec<f64>,
    /// `max_j |a_ij|` of each row `i` of `A` (new numbering).
    pub row_max: Vec<f64>,
}

/// Assembles `B_{min(p_i, p_j), max(p_i, p_j)} += a_k` for every entry `k`,
/// where `p = inverse` maps an original index to its pivot position.
pub fn upper_csc(t: &Triplets, inverse: &[usize], values: &[f64]) -> UpperCsc {
    let n = t.n;
    let mut count = vec![0usize; n + 1];
    for &(i, j) in t.entries.iter().flatten() {
        count[inverse[i].max(inverse[j]) + 1] += 1;
    }
    for k in 0..n {
        count[k + 1] += count[k];
    }
    let ptr = count.clone();
    let nnz = ptr[n];
    let mut row = vec![0usize; nnz];
    let mut val = vec![0.0; nnz];
    let mut row_max = vec![0.0f64; n];
    for (e, &a) in t.entries.iter().zip(values) {
        if let Some((i, j)) = *e {
            let (pi, pj) = (inverse[i], inverse[j]);
            let (r, c) = (pi.min(pj), pi.max(pj));
            let slot = &mut count[c];
            row[*slot] = r;
            val[*slot] = a;
            *slot += 1;
            row_max[r] = row_max[r].max(a.abs());
            row_max[c] = row_max[c].max(a.abs());
        }
    }
    UpperCsc {
        ptr,
        row,
        val,
        row_max,
    }
}
