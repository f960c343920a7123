//! The assembly tree of the multifrontal factorisation: the elimination
//! tree of the ordered pattern, postordered, and its columns grouped into
//! supernodes (fronts).
//!
//! Column `j` joins the supernode of `j - 1` when `parent(j - 1) = j` and
//! either the two columns of `L` nest (`|L_{j-1}| = |L_j| + 1`, a
//! fundamental supernode) or the supernode is still small (relaxed
//! amalgamation, at most [`RELAX_COLUMNS`] columns and [`RELAX_ZEROS`]
//! extra rows): larger fronts let the dense kernel pair a zero pivot of the
//! KKT matrix with its primal neighbour in a 2x2 pivot. The rows of a
//! front are its columns and the union of the structures of `A`'s columns
//! in it and of its children's contribution blocks:
//! `struct(S) = (U_{j in S} struct(A_{*j}) U U_{C child} struct(C)) \ S`,
//! restricted to rows after S.

use crate::ldl::{Symbolic, ROOT};
use crate::ordering;
use crate::pattern::{self, Triplets};

/// Largest supernode formed by relaxed amalgamation.
pub const RELAX_COLUMNS: usize = 16;
/// Largest number of extra (structurally zero) rows accepted per merge.
pub const RELAX_ZEROS: usize = 4;

/// The assembly tree.
#[derive(Debug, Clone)]
pub struct Tree {
    /// `order[k]`: the original index of the k-th column (postordered).
    pub order: Vec<usize>,
    /// First column of each supernode, plus `n` at the end.
    pub first: Vec<usize>,
    /// Parent supernode (`ROOT`: none).
    pub parent: Vec<usize>,
    /// Children of each supernode.
    pub children: Vec<Vec<usize>>,
    /// Rows after the supernode's columns, in increasing order (new numbering).
    pub rows: Vec<Vec<usize>>,
    /// `A`'s lower triangle in the new numbering, by columns: `ptr`, `row`
    /// (rows `>=` the column) and, for each stored entry, the index of the
    /// triplet it comes from.
    pub lower: Lower,
}

/// The lower triangle of `P A P^T` by columns, referring back to the triplets.
#[derive(Debug, Clone)]
pub struct Lower {
    /// Column pointers (n + 1).
    pub ptr: Vec<usize>,
    /// Row (new numbering), `>=` the column.
    pub row: Vec<usize>,
    /// Index of the triplet.
    pub entry: Vec<usize>,
}

/// The position in `order` of each original index (`inverse[order[k]] = k`).
fn lower_pattern(t: &Triplets, inverse: &[usize]) -> Lower {
    let n = t.n;
    let mut count = vec![0usize; n + 1];
    for &(i, j) in t.entries.iter().flatten() {
        count[inverse[i].min(inverse[j]) + 1] += 1;
    }
    for k in 0..n {
        count[k + 1] += count[k];
    }
    let ptr = count.clone();
    let mut row = vec![0usize; ptr[n]];
    let mut entry = vec![0usize; ptr[n]];
    for (e, ij) in t.entries.iter().enumerate() {
        if let Some((i, j)) = *ij {
            let (pi, pj) = (inverse[i], inverse[j]);
            let slot = &mut count[pi.min(pj)];
            row[*slot] = pi.max(pj);
            entry[*slot] = e;
            *slot += 1;
        }
    }
    Lower { ptr, row, entry }
}

/// A postorder of the forest `parent` (children before parents, each
/// subtree contiguous): `post[k]` is the node at position k.
fn postorder(parent: &[usize]) -> Vec<usize> {
    let n = parent.len();
    let mut head = vec![ROOT; n];
    let mut next = vec![ROOT; n];
    for j in (0..n).rev() {
        if parent[j] != ROOT {
            next[j] = head[parent[j]];
            head[parent[j]] = j;
        }
    }
    let mut post = Vec::with_capacity(n);
    let mut stack = Vec::new();
    for root in (0..n).filter(|&j| parent[j] == ROOT) {
        stack.push(root);
        while let Some(&j) = stack.last() {
            let child = head[j];
            if child == ROOT {
                stack.pop();
                post.push(j);
            } else {
                head[j] = next[child];
                stack.push(child);
            }
        }
    }
    post
}

impl Tree {
    /// The assembly tree of the pattern `t` for the fill-reducing `order`.
    pub fn new(t: &Triplets, order: &[usize]) -> Tree {
        let n = t.n;
        let zeros = vec![0.0; t.entries.len()];
        let b = pattern::upper_csc(t, &ordering::inverse(order), &zeros);
        let post = postorder(&Symbolic::new(&b).parent);
        let order: Vec<usize> = post.iter().map(|&k| order[k]).collect();
        let inverse = ordering::inverse(&order);
        let b = pattern::upper_csc(t, &inverse, &zeros);
        let s = Symbolic::new(&b);
        let count = |j: usize| s.lp[j + 1] - s.lp[j];
        let mut first = vec![0];
        for j in 1..n {
            let start = *first.last().unwrap_or(&0);
            let chained = s.parent[j - 1] == j;
            let nested = count(j - 1) == count(j) + 1;
            let small = j - start < RELAX_COLUMNS && count(j - 1) + RELAX_ZEROS > count(j);
            if !(chained && (nested || small)) {
                first.push(j);
            }
        }
        first.push(n);
        let lower = lower_pattern(t, &inverse);
        let (parent, rows) = structures(&first, &s.parent, &lower, n);
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); parent.len()];
        for (c, &p) in parent.iter().enumerate() {
            if p != ROOT {
                children[p].push(c);
            }
        }
        Tree {
            order,
            first,
            parent,
            children,
            rows,
            lower,
        }
    }

    /// Number of supernodes.
    pub fn len(&self) -> usize {
        self.parent.len()
    }

    /// Whether the tree has no supernode (never for n >= 1).
    pub fn is_empty(&self) -> bool {
        self.parent.is_empty()
    }

    /// Entries of `L` if no pivot is delayed: `sum_S c (c - 1) / 2 + c r`
    /// for `c` columns and `r` rows below.
    pub fn lnz(&self) -> usize {
        (0..self.len())
            .map(|s| {
                let c = self.first[s + 1] - self.first[s];
                c * (c - 1) / 2 + c * self.rows[s].len()
            })
            .sum()
    }
}

/// Parent supernode and row structure of each supernode.
fn structures(
    first: &[usize],
    col_parent: &[usize],
    lower: &Lower,
    n: usize,
) -> (Vec<usize>, Vec<Vec<usize>>) {
    let ns = first.len() - 1;
    let mut node = vec![0usize; n];
    for s in 0..ns {
        node[first[s]..first[s + 1]].fill(s);
    }
    let parent: Vec<usize> = (0..ns)
        .map(|s| match col_parent[first[s + 1] - 1] {
            ROOT => ROOT,
            p => node[p],
        })
        .collect();
    let mut rows: Vec<Vec<usize>> = vec![Vec::new(); ns];
    let mut mark = vec![usize::MAX; n];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); ns];
    for s in 0..ns {
        if parent[s] != ROOT {
            children[parent[s]].push(s);
        }
    }
    for s in 0..ns {
        let last = first[s + 1];
        let mut r = Vec::new();
        for j in first[s]..last {
            for &i in &lower.row[lower.ptr[j]..lower.ptr[j + 1]] {
                if i >= last && mark[i] != s {
                    mark[i] = s;
                    r.push(i);
                }
            }
        }
        for &c in &children[s] {
            for &i in &rows[c] {
                if i >= last && mark[i] != s {
                    mark[i] = s;
                    r.push(i);
                }
            }
        }
        r.sort_unstable();
        rows[s] = r;
    }
    (parent, rows)
}
