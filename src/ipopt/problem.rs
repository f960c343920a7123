//! The [`Problem`] trait that users implement, and its validation.

use std::collections::HashMap;

use super::error::Error;

/// A smooth NLP:  min f(x)  s.t.  g_L <= g(x) <= g_U,  x_L <= x <= x_U.
///
/// Indices in the sparsity structures are zero-based. Duplicate Jacobian
/// entries are summed by Ipopt; duplicate Hessian entries are rejected.
pub trait Problem {
    /// Number of variables n.
    fn num_variables(&self) -> usize;
    /// Number of constraints m.
    fn num_constraints(&self) -> usize;
    /// Writes x_L and x_U (use f64::INFINITY / NEG_INFINITY for none).
    fn variable_bounds(&self, x_l: &mut [f64], x_u: &mut [f64]);
    /// Writes g_L and g_U.
    fn constraint_bounds(&self, g_l: &mut [f64], g_u: &mut [f64]);
    /// Writes the starting point.
    fn initial_point(&self, x: &mut [f64]);
    /// Starting multipliers for a warm start (lambda: m, z_l: n, z_u: n); return false for none.
    fn initial_multipliers(&self, _lambda: &mut [f64], _z_l: &mut [f64], _z_u: &mut [f64]) -> bool {
        false
    }
    /// f(x). `new_x` is true when x changed since the previous callback (caching allowed). Return None on evaluation failure.
    fn objective(&mut self, x: &[f64], new_x: bool) -> Option<f64>;
    /// grad f(x) into `grad` (length n). false on failure.
    fn objective_gradient(&mut self, x: &[f64], new_x: bool, grad: &mut [f64]) -> bool;
    /// g(x) into `g` (length m). false on failure.
    fn constraints(&mut self, x: &[f64], new_x: bool, g: &mut [f64]) -> bool;
    /// Sparsity of the constraint Jacobian: (row, col) triplets, called once.
    fn jacobian_structure(&self) -> Vec<(usize, usize)>;
    /// Values in the order of `jacobian_structure`. false on failure.
    fn jacobian_values(&mut self, x: &[f64], new_x: bool, values: &mut [f64]) -> bool;
    /// Whether `hessian_structure`/`hessian_values` are implemented (default true). If false, the solver sets hessian_approximation = limited-memory.
    fn has_exact_hessian(&self) -> bool {
        true
    }
    /// Lower-triangle (row >= col) sparsity of the Hessian of the Lagrangian, called once.
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    /// Values of  sigma * Hess f(x) + sum_i lambda_i Hess g_i(x)  in the order of `hessian_structure`.
    fn hessian_values(
        &mut self,
        _x: &[f64],
        _new_x: bool,
        _obj_factor: f64,
        _lambda: &[f64],
        _values: &mut [f64],
    ) -> bool {
        false
    }
    /// Optional user scaling (objective factor, variable factors, constraint factors); None for none. When Some, the solver sets nlp_scaling_method = user-scaling.
    fn scaling(&self) -> Option<Scaling> {
        None
    }
}

/// User scaling of the NLP: Ipopt solves the problem with
/// f~ = objective * f,  x~_j = variables_j * x_j,  g~_i = constraints_i * g_i.
#[derive(Debug, Clone, PartialEq)]
pub struct Scaling {
    /// Factor of the objective (negative values turn minimisation into maximisation).
    pub objective: f64,
    /// One factor per variable (length n), or `None` for no variable scaling.
    pub variables: Option<Vec<f64>>,
    /// One factor per constraint (length m), or `None` for no constraint scaling.
    pub constraints: Option<Vec<f64>>,
}

/// Everything that Ipopt copies from the problem before the solve, validated.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    pub n: usize,
    pub m: usize,
    pub x_l: Vec<f64>,
    pub x_u: Vec<f64>,
    pub g_l: Vec<f64>,
    pub g_u: Vec<f64>,
    pub x0: Vec<f64>,
    pub jac: Vec<(usize, usize)>,
    /// `None` when the problem has no exact Hessian.
    pub hess: Option<Vec<(usize, usize)>>,
    pub scaling: Option<Scaling>,
}

/// Checks that `value` fits Ipopt's `Index` (i32).
pub(crate) fn check_index(what: &'static str, value: usize) -> Result<(), Error> {
    if i32::try_from(value).is_ok() {
        Ok(())
    } else {
        Err(Error::TooLarge { what, value })
    }
}

/// Validates the Jacobian structure of an m x n problem: every (row, col) in range.
pub(crate) fn validate_jacobian(jac: &[(usize, usize)], m: usize, n: usize) -> Result<(), Error> {
    for (entry, &(row, col)) in jac.iter().enumerate() {
        if row >= m || col >= n {
            return Err(Error::JacobianIndexOutOfRange {
                entry,
                row,
                col,
                rows: m,
                cols: n,
            });
        }
    }
    Ok(())
}

/// Validates a Hessian structure: in range, lower triangle (row >= col), no duplicates.
pub(crate) fn validate_hessian(hess: &[(usize, usize)], n: usize) -> Result<(), Error> {
    let mut seen: HashMap<(usize, usize), usize> = HashMap::with_capacity(hess.len());
    for (entry, &(row, col)) in hess.iter().enumerate() {
        if row >= n || col >= n {
            return Err(Error::HessianIndexOutOfRange { entry, row, col, n });
        }
        if row < col {
            return Err(Error::HessianUpperTriangle { entry, row, col });
        }
        if let Some(&first) = seen.get(&(row, col)) {
            return Err(Error::DuplicateHessianEntry {
                first,
                second: entry,
                row,
                col,
            });
        }
        seen.insert((row, col), entry);
    }
    Ok(())
}

/// Bounds are valid when neither is NaN and lower <= upper.
fn bounds_ok(lower: f64, upper: f64) -> bool {
    !lower.is_nan() && !upper.is_nan() && lower <= upper
}

/// Checks that a scaling vector has the right length and finite nonzero entries.
fn validate_factors(what: &'static str, factors: &[f64], expected: usize) -> Result<(), Error> {
    if factors.len() != expected {
        return Err(Error::LengthMismatch {
            what,
            expected,
            actual: factors.len(),
        });
    }
    for (index, &value) in factors.iter().enumerate() {
        if !value.is_finite() || value == 0.0 {
            return Err(Error::InvalidScaling { what, index, value });
        }
    }
    Ok(())
}

impl Layout {
    /// Queries and validates everything Ipopt needs before `CreateIpoptProblem`.
    pub(crate) fn from_problem<P: Problem + ?Sized>(problem: &P) -> Result<Layout, Error> {
        let n = problem.num_variables();
        let m = problem.num_constraints();
        if n == 0 {
            return Err(Error::NoVariables);
        }
        check_index("number of variables", n)?;
        check_index("number of constraints", m)?;

        let mut x_l = vec![f64::NEG_INFINITY; n];
        let mut x_u = vec![f64::INFINITY; n];
        problem.variable_bounds(&mut x_l, &mut x_u);
        for (index, (&lower, &upper)) in x_l.iter().zip(&x_u).enumerate() {
            if !bounds_ok(lower, upper) {
                return Err(Error::InvalidVariableBounds {
                    index,
                    lower,
                    upper,
                });
            }
        }
        let mut g_l = vec![f64::NEG_INFINITY; m];
        let mut g_u = vec![f64::INFINITY; m];
        problem.constraint_bounds(&mut g_l, &mut g_u);
        for (index, (&lower, &upper)) in g_l.iter().zip(&g_u).enumerate() {
            if !bounds_ok(lower, upper) {
                return Err(Error::InvalidConstraintBounds {
                    index,
                    lower,
                    upper,
                });
            }
        }

        let mut x0 = vec![0.0; n];
        problem.initial_point(&mut x0);
        if let Some(index) = x0.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFiniteValue {
                callback: "initial_point",
                index,
            });
        }

        let jac = problem.jacobian_structure();
        check_index("number of Jacobian nonzeros", jac.len())?;
        validate_jacobian(&jac, m, n)?;

        let hess = if problem.has_exact_hessian() {
            let hess = problem.hessian_structure();
            check_index("number of Hessian nonzeros", hess.len())?;
            validate_hessian(&hess, n)?;
            Some(hess)
        } else {
            None
        };

        let scaling = problem.scaling();
        if let Some(s) = &scaling {
            validate_factors("objective", &[s.objective], 1)?;
            if let Some(v) = &s.variables {
                validate_factors("variables", v, n)?;
            }
            if let Some(c) = &s.constraints {
                validate_factors("constraints", c, m)?;
            }
        }

        Ok(Layout {
            n,
            m,
            x_l,
            x_u,
            g_l,
            g_u,
            x0,
            jac,
            hess,
            scaling,
        })
    }
}
