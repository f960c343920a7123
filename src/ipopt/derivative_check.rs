//! A finite-difference check of a [`Problem`]'s derivatives, written in Rust
//! (independent of Ipopt's own `derivative_test`).
//!
//! With h_j = step * max(1, |x_j|) and central differences
//!
//! ```text
//! df/dx_j      ~ (f(x + h_j e_j) - f(x - h_j e_j)) / (2 h_j)
//! dg_i/dx_j    ~ (g_i(x + h_j e_j) - g_i(x - h_j e_j)) / (2 h_j)
//! H_ij         ~ (dL/dx_i(x + h_j e_j) - dL/dx_i(x - h_j e_j)) / (2 h_j),
//!                dL/dx = sigma grad f(x) + J(x)^T lambda,
//! ```
//!
//! every entry of the dense gradient, Jacobian and lower-triangle Hessian is
//! compared with the declared values, including entries outside the declared
//! sparsity (analytic value 0, reported as "missing from sparsity" when
//! |fd| > `zero_threshold`). The error measure is
//! `rel = |analytic - fd| / max(1, |fd|)`. The check costs 2n evaluations of
//! each callback and O(n (n + m) + nnz) arithmetic, with O(n + m + nnz) memory.

use std::collections::HashMap;
use std::fmt;

use super::error::Error;
use super::problem::{validate_hessian, validate_jacobian, Problem};

/// Parameters of [`check_derivatives`].
#[derive(Debug, Clone, PartialEq)]
pub struct CheckSettings {
    /// Relative step: h_j = step * max(1, |x_j|) (default 1e-6).
    pub step: f64,
    /// Largest accepted relative error, used by [`DerivativeReport::is_ok`] (default 1e-4).
    pub tolerance: f64,
    /// A finite difference with |fd| <= zero_threshold outside the declared
    /// sparsity is treated as an exact zero and ignored (default 1e-6).
    pub zero_threshold: f64,
    /// How many worst entries the report keeps (default 20).
    pub max_reported: usize,
}

impl Default for CheckSettings {
    fn default() -> Self {
        CheckSettings {
            step: 1e-6,
            tolerance: 1e-4,
            zero_threshold: 1e-6,
            max_reported: 20,
        }
    }
}

/// Which derivative an entry belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DerivativeKind {
    /// grad f (row is always 0, col is the variable).
    Gradient,
    /// Constraint Jacobian J (row: constraint, col: variable).
    Jacobian,
    /// Lower triangle of the Hessian of the Lagrangian (row >= col).
    Hessian,
}

impl fmt::Display for DerivativeKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            DerivativeKind::Gradient => "gradient",
            DerivativeKind::Jacobian => "jacobian",
            DerivativeKind::Hessian => "hessian",
        })
    }
}

/// One compared entry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DerivativeEntry {
    /// Gradient, Jacobian or Hessian.
    pub kind: DerivativeKind,
    /// Row index (0 for the gradient).
    pub row: usize,
    /// Column index.
    pub col: usize,
    /// The declared value (0 when outside the declared sparsity).
    pub analytic: f64,
    /// The central finite difference.
    pub finite_difference: f64,
    /// |analytic - fd|.
    pub abs_error: f64,
    /// |analytic - fd| / max(1, |fd|) (infinite if either is NaN).
    pub rel_error: f64,
    /// False when the entry is not in the declared sparsity structure.
    pub in_sparsity: bool,
}

impl fmt::Display for DerivativeEntry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} ({}, {}): analytic {:.10e}, fd {:.10e}, abs {:.3e}, rel {:.3e}",
            self.kind,
            self.row,
            self.col,
            self.analytic,
            self.finite_difference,
            self.abs_error,
            self.rel_error
        )?;
        if !self.in_sparsity {
            f.write_str(" [missing from sparsity]")?;
        }
        Ok(())
    }
}

/// Error statistics of one derivative kind.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct KindSummary {
    /// Number of entries compared (declared ones plus missing ones above the threshold).
    pub checked: usize,
    /// Largest |analytic - fd|.
    pub max_abs_error: f64,
    /// Largest relative error.
    pub max_rel_error: f64,
    /// Entries with |fd| > zero_threshold that are not in the declared sparsity.
    pub missing_from_sparsity: usize,
}

/// The result of [`check_derivatives`].
#[derive(Debug, Clone, PartialEq)]
pub struct DerivativeReport {
    /// The gradient of the objective.
    pub gradient: KindSummary,
    /// The constraint Jacobian.
    pub jacobian: KindSummary,
    /// The Hessian of the Lagrangian (`None` if the problem has no exact Hessian).
    pub hessian: Option<KindSummary>,
    /// The worst entries of all kinds, by decreasing relative error.
    pub worst: Vec<DerivativeEntry>,
    /// Entries missing from the declared sparsity (at most `max_reported`).
    pub missing: Vec<DerivativeEntry>,
    /// The tolerance of the [`CheckSettings`].
    pub tolerance: f64,
}

impl DerivativeReport {
    /// The largest relative error over all kinds.
    pub fn max_rel_error(&self) -> f64 {
        let h = self.hessian.map_or(0.0, |s| s.max_rel_error);
        self.gradient
            .max_rel_error
            .max(self.jacobian.max_rel_error)
            .max(h)
    }

    /// True when every relative error is <= `tol`.
    pub fn passes(&self, tol: f64) -> bool {
        self.max_rel_error() <= tol
    }

    /// [`DerivativeReport::passes`] with the tolerance of the settings.
    pub fn is_ok(&self) -> bool {
        self.passes(self.tolerance)
    }
}

impl fmt::Display for DerivativeReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let line = |f: &mut fmt::Formatter<'_>, name: &str, s: &KindSummary| {
            writeln!(
                f,
                "{name:>9}: {} entries, max abs {:.3e}, max rel {:.3e}, {} missing from sparsity",
                s.checked, s.max_abs_error, s.max_rel_error, s.missing_from_sparsity
            )
        };
        line(f, "gradient", &self.gradient)?;
        line(f, "jacobian", &self.jacobian)?;
        match &self.hessian {
            Some(h) => line(f, "hessian", h)?,
            None => writeln!(f, "  hessian: not checked (no exact Hessian)")?,
        }
        writeln!(
            f,
            "{} (tolerance {:.1e}); worst entries:",
            if self.is_ok() { "PASS" } else { "FAIL" },
            self.tolerance
        )?;
        for e in &self.worst {
            writeln!(f, "  {e}")?;
        }
        Ok(())
    }
}

/// Accumulates compared entries.
struct Collector {
    max_reported: usize,
    zero_threshold: f64,
    worst: Vec<DerivativeEntry>,
    missing: Vec<DerivativeEntry>,
}

impl Collector {
    fn add(
        &mut self,
        summary: &mut KindSummary,
        kind: DerivativeKind,
        (row, col): (usize, usize),
        analytic: f64,
        fd: f64,
        in_sparsity: bool,
    ) {
        if !in_sparsity && fd.abs() <= self.zero_threshold {
            return;
        }
        let abs_error = (analytic - fd).abs();
        let rel_error = if abs_error.is_nan() {
            f64::INFINITY
        } else {
            abs_error / fd.abs().max(1.0)
        };
        let entry = DerivativeEntry {
            kind,
            row,
            col,
            analytic,
            finite_difference: fd,
            abs_error,
            rel_error,
            in_sparsity,
        };
        summary.checked += 1;
        summary.max_abs_error = summary.max_abs_error.max(abs_error);
        summary.max_rel_error = summary.max_rel_error.max(rel_error);
        if !in_sparsity {
            summary.missing_from_sparsity += 1;
            if self.missing.len() < self.max_reported {
                self.missing.push(entry);
            }
        }
        self.worst.push(entry);
        if self.worst.len() > 2 * self.max_reported.max(1) {
            self.trim();
        }
    }

    fn trim(&mut self) {
        self.worst
            .sort_by(|a, b| b.rel_error.total_cmp(&a.rel_error));
        self.worst.truncate(self.max_reported);
    }
}

fn fail(callback: &'static str) -> Error {
    Error::EvaluationFailed { callback }
}

fn check_len(what: &'static str, v: &[f64], expected: usize) -> Result<(), Error> {
    if v.len() == expected {
        Ok(())
    } else {
        Err(Error::LengthMismatch {
            what,
            expected,
            actual: v.len(),
        })
    }
}

/// Values of the problem's derivatives at one point.
struct Eval {
    f: f64,
    grad: Vec<f64>,
    g: Vec<f64>,
    jac: Vec<f64>,
}

fn evaluate<P: Problem + ?Sized>(
    problem: &mut P,
    x: &[f64],
    m: usize,
    nnz: usize,
) -> Result<Eval, Error> {
    let f = problem.objective(x, true).ok_or(fail("objective"))?;
    let mut grad = vec![0.0; x.len()];
    if !problem.objective_gradient(x, false, &mut grad) {
        return Err(fail("objective_gradient"));
    }
    let mut g = vec![0.0; m];
    if !problem.constraints(x, false, &mut g) {
        return Err(fail("constraints"));
    }
    let mut jac = vec![0.0; nnz];
    if !problem.jacobian_values(x, false, &mut jac) {
        return Err(fail("jacobian_values"));
    }
    Ok(Eval { f, grad, g, jac })
}

/// Groups triplet values by column, summing duplicates: `cols\[j\]` = \[(row, value)\].
fn by_column(structure: &[(usize, usize)], values: &[f64], n: usize) -> Vec<Vec<(usize, f64)>> {
    let mut sums: HashMap<(usize, usize), f64> = HashMap::with_capacity(structure.len());
    for (&rc, &v) in structure.iter().zip(values) {
        *sums.entry(rc).or_insert(0.0) += v;
    }
    let mut cols = vec![Vec::new(); n];
    for ((r, c), v) in sums {
        cols[c].push((r, v));
    }
    cols
}

/// Gradient of the Lagrangian, sigma grad f + J^T lambda.
fn lagrangian_gradient(e: &Eval, jac: &[(usize, usize)], lambda: &[f64], sigma: f64) -> Vec<f64> {
    let mut gl: Vec<f64> = e.grad.iter().map(|v| sigma * v).collect();
    for (&(r, c), &v) in jac.iter().zip(&e.jac) {
        gl[c] += lambda[r] * v;
    }
    gl
}

/// Compares the derivatives of `problem` at `x` with central finite differences.
///
/// `lambda` (length m) and `sigma` are the constraint multipliers and the
/// objective factor of the Hessian of the Lagrangian
/// `sigma * Hess f(x) + sum_i lambda_i Hess g_i(x)`. The Hessian is skipped
/// when [`Problem::has_exact_hessian`] is false. Returns an error for wrong
/// lengths, invalid sparsity structures or a callback that reports failure.
pub fn check_derivatives<P: Problem + ?Sized>(
    problem: &mut P,
    x: &[f64],
    lambda: &[f64],
    sigma: f64,
    settings: &CheckSettings,
) -> Result<DerivativeReport, Error> {
    let n = problem.num_variables();
    let m = problem.num_constraints();
    check_len("x", x, n)?;
    check_len("lambda", lambda, m)?;
    let jac_s = problem.jacobian_structure();
    validate_jacobian(&jac_s, m, n)?;
    let hess_s = if problem.has_exact_hessian() {
        let h = problem.hessian_structure();
        validate_hessian(&h, n)?;
        Some(h)
    } else {
        None
    };

    let at_x = evaluate(problem, x, m, jac_s.len())?;
    let jac_cols = by_column(&jac_s, &at_x.jac, n);
    let hess_cols = match &hess_s {
        Some(h) => {
            let mut values = vec![0.0; h.len()];
            if !problem.hessian_values(x, false, sigma, lambda, &mut values) {
                return Err(fail("hessian_values"));
            }
            Some(by_column(h, &values, n))
        }
        None => None,
    };

    let mut out = Collector {
        max_reported: settings.max_reported,
        zero_threshold: settings.zero_threshold,
        worst: Vec::new(),
        missing: Vec::new(),
    };
    let mut gradient = KindSummary::default();
    let mut jacobian = KindSummary::default();
    let mut hessian = KindSummary::default();

    // Dense scratch columns: analytic values and "declared" markers.
    let mut jac_col = vec![0.0; m];
    let mut jac_mark = vec![false; m];
    let mut hess_col = vec![0.0; n];
    let mut hess_mark = vec![false; n];
    let mut xp = x.to_vec();

    for j in 0..n {
        let h = settings.step * x[j].abs().max(1.0);
        xp[j] = x[j] + h;
        let plus = evaluate(problem, &xp, m, jac_s.len())?;
        xp[j] = x[j] - h;
        let minus = evaluate(problem, &xp, m, jac_s.len())?;
        xp[j] = x[j];
        let d = 2.0 * h;

        out.add(
            &mut gradient,
            DerivativeKind::Gradient,
            (0, j),
            at_x.grad[j],
            (plus.f - minus.f) / d,
            true,
        );

        for &(r, v) in &jac_cols[j] {
            jac_col[r] = v;
            jac_mark[r] = true;
        }
        for i in 0..m {
            let fd = (plus.g[i] - minus.g[i]) / d;
            out.add(
                &mut jacobian,
                DerivativeKind::Jacobian,
                (i, j),
                jac_col[i],
                fd,
                jac_mark[i],
            );
        }
        for &(r, _) in &jac_cols[j] {
            jac_col[r] = 0.0;
            jac_mark[r] = false;
        }

        if let Some(cols) = &hess_cols {
            let gp = lagrangian_gradient(&plus, &jac_s, lambda, sigma);
            let gm = lagrangian_gradient(&minus, &jac_s, lambda, sigma);
            for &(r, v) in &cols[j] {
                hess_col[r] = v;
                hess_mark[r] = true;
            }
            for i in j..n {
                let fd = (gp[i] - gm[i]) / d;
                out.add(
                    &mut hessian,
                    DerivativeKind::Hessian,
                    (i, j),
                    hess_col[i],
                    fd,
                    hess_mark[i],
                );
            }
            for &(r, _) in &cols[j] {
                hess_col[r] = 0.0;
                hess_mark[r] = false;
            }
        }
    }

    out.trim();
    Ok(DerivativeReport {
        gradient,
        jacobian,
        hessian: hess_cols.map(|_| hessian),
        worst: out.worst,
        missing: out.missing,
        tolerance: settings.tolerance,
    })
}
