//! The NLP's variables and where the transcription's pieces write their derivatives.
//!
//! Variables, in this order: u_n (n = 0..N, u_0 only when it is free), then tau_n
//! (n = 0..N-1), d entries each. Criteria and constraints name variables as [`Var`] and
//! never see the layout; sinks translate to NLP indices and drop fixed variables.
use std::collections::HashMap;

/// One scalar variable of the discrete problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Var {
    /// Component i of u_n.
    U(usize, usize),
    /// Component i of tau_n.
    Tau(usize, usize),
}

/// Where each variable sits in the NLP's x.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// Degrees of freedom d.
    pub dofs: usize,
    /// Intervals N.
    pub intervals: usize,
    /// Whether u_0 is a variable.
    pub initial_free: bool,
}

impl Layout {
    /// Index of `var` in x, or None for a fixed variable (u_0 when fixed).
    #[inline]
    pub fn index(&self, var: Var) -> Option<usize> {
        let d = self.dofs;
        let first = if self.initial_free { 0 } else { 1 };
        match var {
            Var::U(n, i) => {
                if n < first {
                    None
                } else {
                    Some((n - first) * d + i)
                }
            }
            Var::Tau(n, i) => Some(self.u_count() + n * d + i),
        }
    }

    /// Number of configuration variables.
    pub fn u_count(&self) -> usize {
        let first = if self.initial_free { 0 } else { 1 };
        (self.intervals + 1 - first) * self.dofs
    }

    /// Number of variables n_x.
    pub fn len(&self) -> usize {
        self.u_count() + self.intervals * self.dofs
    }

    /// Whether there are no variables.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Receives first derivatives d f / d var.
pub trait GradientSink {
    /// Adds `value` to df/d`var`.
    fn add(&mut self, var: Var, value: f64);
}

/// Receives second derivatives. `add(a, b, v)` adds v to H_ab and, for a != b, to H_ba:
/// callers add each unordered pair of distinct variables once (a symmetric block between
/// two different groups of variables once, a diagonal block's lower triangle only).
pub trait HessianSink {
    /// Adds `value` to H_ab (and H_ba).
    fn add(&mut self, a: Var, b: Var, value: f64);
}

/// A dense gradient over x.
pub(crate) struct DenseGradient<'a> {
    /// The layout.
    pub layout: &'a Layout,
    /// The gradient, n_x entries.
    pub values: &'a mut [f64],
    /// Scale applied to every entry.
    pub scale: f64,
}

impl GradientSink for DenseGradient<'_> {
    fn add(&mut self, var: Var, value: f64) {
        if let Some(i) = self.layout.index(var) {
            self.values[i] += self.scale * value;
        }
    }
}

/// Collects the lower-triangle sparsity of a Hessian.
pub(crate) struct HessianPattern<'a> {
    /// The layout.
    pub layout: &'a Layout,
    /// (row, col) with row >= col, in first-seen order.
    pub entries: Vec<(usize, usize)>,
    /// Index of each entry.
    pub index: HashMap<(usize, usize), usize>,
    /// The emitted sequence: (key, entry index) of every `add` of a pair of variables.
    pub sequence: Vec<((usize, usize), usize)>,
}

impl<'a> HessianPattern<'a> {
    /// An empty pattern.
    pub fn new(layout: &'a Layout) -> Self {
        HessianPattern {
            layout,
            entries: Vec::new(),
            index: HashMap::new(),
            sequence: Vec::new(),
        }
    }
}

impl HessianSink for HessianPattern<'_> {
    fn add(&mut self, a: Var, b: Var, _value: f64) {
        if let (Some(i), Some(j)) = (self.layout.index(a), self.layout.index(b)) {
            let key = (i.max(j), i.min(j));
            let next = self.entries.len();
            let k = *self.index.entry(key).or_insert(next);
            if k == next {
                self.entries.push(key);
            }
            self.sequence.push((key, k));
        }
    }
}

/// Accumulates Hessian values into a fixed pattern, expecting the entries in the order
/// that [`HessianPattern`] recorded (`sequence`): each `add` then costs one comparison
/// instead of a hash lookup. An entry out of that order falls back to the index.
pub(crate) struct HessianSequence<'a> {
    /// The layout.
    pub layout: &'a Layout,
    /// The recorded sequence of (key, entry index).
    pub sequence: &'a [((usize, usize), usize)],
    /// The pattern's index (the fallback).
    pub index: &'a HashMap<(usize, usize), usize>,
    /// Values, one per pattern entry.
    pub values: &'a mut [f64],
    /// Position in `sequence`.
    pub next: usize,
}

impl HessianSink for HessianSequence<'_> {
    #[inline]
    fn add(&mut self, a: Var, b: Var, value: f64) {
        if let (Some(i), Some(j)) = (self.layout.index(a), self.layout.index(b)) {
            let key = (i.max(j), i.min(j));
            let k = match self.sequence.get(self.next) {
                Some(&(expected, k)) if expected == key => k,
                _ => self.index[&key],
            };
            self.next += 1;
            self.values[k] += value;
        }
    }
}

/// Adds the block B (d x d) of d^2 f / du_{n1} du_{n2}: for n1 == n2 its lower triangle
/// (B symmetric), else all of it.
pub fn add_u_block(
    sink: &mut dyn HessianSink,
    n1: usize,
    n2: usize,
    block: &nalgebra::DMatrix<f64>,
    scale: f64,
) {
    let d = block.nrows();
    for j in 0..d {
        for k in 0..d {
            if n1 == n2 && k > j {
                continue;
            }
            sink.add(Var::U(n1, j), Var::U(n2, k), scale * block[(j, k)]);
        }
    }
}

/// A [`GradientSink`] into a dense gradient through an index map (None: not a variable):
/// values\[index(var)\] += factor * value.
pub(crate) struct IndexedGradient<'a, F: Fn(Var) -> Option<usize>> {
    /// The NLP index of a variable.
    pub index: F,
    /// The gradient.
    pub values: &'a mut [f64],
    /// The term's weight.
    pub factor: f64,
}

impl<F: Fn(Var) -> Option<usize>> GradientSink for IndexedGradient<'_, F> {
    fn add(&mut self, var: Var, value: f64) {
        if let Some(i) = (self.index)(var) {
            self.values[i] += self.factor * value;
        }
    }
}
