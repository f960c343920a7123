//! The first-order check of a solution in physical units, with the solution's own scales.
//!
//! Ipopt stops when the scaled NLP's KKT residuals are below its tolerances; its scales
//! come from the start. After a solve the multipliers are taken back to physical units,
//!
//!   lambda_r = s_r lambda~_r / s_f,   z_i = d_i z~_i / s_f,
//!
//! (for the scaled problem s_f f(x), s_r g_r(x) in x~ = d x), and the KKT conditions of the
//! unscaled problem are measured with the factors s_f', d', s_r' that the problem takes
//! from the solution itself:
//!
//!   stationarity = max_i (s_f' / d_i') |df/dx_i + sum_r lambda_r dg_r/dx_i - z_l,i + z_u,i|,
//!   feasibility  = max_r s_r' dist(g_r(x), [g_l,r, g_u,r]) (and the variable bounds, by d').
//!
//! s_f' / d_i' is the objective's scale per natural unit of x_i (1 rad, the system's size,
//! the reference torque): a stationarity of 1e-6 says that no variable moved by its unit
//! changes the Lagrangian by more than 1e-6 of the objective's scale to first order.
use crate::ipopt::Problem;

/// The first-order residuals of a solution in physical units.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PhysicalKkt {
    /// Largest stationarity residual relative to the solution's own scales.
    #[serde(with = "super::numbers::one")]
    pub stationarity: f64,
    /// Largest constraint or bound violation, relative to the solution's own row scales.
    #[serde(with = "super::numbers::one")]
    pub feasibility: f64,
    /// The thresholds (stationarity, feasibility) the check applies.
    pub thresholds: (f64, f64),
    /// Both below their thresholds.
    pub passed: bool,
}

impl Default for PhysicalKkt {
    /// Not checked (no solution point): NaN residuals, not passed.
    fn default() -> Self {
        PhysicalKkt {
            stationarity: f64::NAN,
            feasibility: f64::NAN,
            thresholds: (STATIONARITY_TOL, FEASIBILITY_TOL),
            passed: false,
        }
    }
}

/// Largest stationarity residual [`PhysicalKkt::stationarity`] that counts as a first-order
/// point: 100 x Ipopt's default tol of [`super::solve::SolveOptions`], which Ipopt applies to
/// a dual infeasibility divided by the multipliers' size.
pub const STATIONARITY_TOL: f64 = 1e-6;

/// Largest relative violation that counts as feasible: 100 x the relative constr_viol_tol
/// of the scaled NLP.
pub const FEASIBILITY_TOL: f64 = 1e-8;

/// Multipliers of the unscaled problem: grad f + J^T lambda - z_l + z_u = 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Multipliers {
    /// Constraint multipliers.
    pub lambda: Vec<f64>,
    /// Lower-bound multipliers (>= 0).
    pub z_l: Vec<f64>,
    /// Upper-bound multipliers (>= 0).
    pub z_u: Vec<f64>,
}

impl Multipliers {
    /// The physical multipliers of those Ipopt returned for the scaled problem with the
    /// factors (s_f, s_r, d).
    pub fn from_scaled(
        (s_f, s_r, d): (f64, &[f64], &[f64]),
        lambda: &[f64],
        z_l: &[f64],
        z_u: &[f64],
    ) -> Self {
        let bound = |z: &[f64]| z.iter().zip(d).map(|(z, d)| z * d / s_f).collect();
        Multipliers {
            lambda: lambda.iter().zip(s_r).map(|(l, s)| l * s / s_f).collect(),
            z_l: bound(z_l),
            z_u: bound(z_u),
        }
    }
}

/// The residuals of (x, multipliers) for the unscaled `problem`, measured with the factors
/// (s_f', s_r', d') (see the module doc). None when a callback fails at x.
pub fn physical_kkt<P: Problem>(
    problem: &mut P,
    (s_f, s_r, d): (f64, &[f64], &[f64]),
    x: &[f64],
    mult: &Multipliers,
) -> Option<PhysicalKkt> {
    let (n, m) = (problem.num_variables(), problem.num_constraints());
    let mut grad = vec![0.0; n];
    if !problem.objective_gradient(x, true, &mut grad) {
        return None;
    }
    let structure = problem.jacobian_structure();
    let mut values = vec![0.0; structure.len()];
    if !problem.jacobian_values(x, false, &mut values) {
        return None;
    }
    for (&(r, c), v) in structure.iter().zip(&values) {
        grad[c] += v * mult.lambda[r];
    }
    let stationarity = (0..n)
        .map(|i| (s_f / d[i] * (grad[i] - mult.z_l[i] + mult.z_u[i])).abs())
        .fold(0.0, f64::max);
    let mut g = vec![0.0; m];
    if !problem.constraints(x, false, &mut g) {
        return None;
    }
    let (mut g_l, mut g_u) = (vec![0.0; m], vec![0.0; m]);
    problem.constraint_bounds(&mut g_l, &mut g_u);
    let (mut x_l, mut x_u) = (vec![0.0; n], vec![0.0; n]);
    problem.variable_bounds(&mut x_l, &mut x_u);
    let outside = |v: f64, lo: f64, hi: f64| (lo - v).max(v - hi).max(0.0);
    let rows = (0..m).map(|r| s_r[r] * outside(g[r], g_l[r], g_u[r]));
    let vars = (0..n).map(|i| d[i] * outside(x[i], x_l[i], x_u[i]));
    let feasibility = rows.chain(vars).fold(0.0, f64::max);
    let thresholds = (STATIONARITY_TOL, FEASIBILITY_TOL);
    Some(PhysicalKkt {
        stationarity,
        feasibility,
        thresholds,
        passed: stationarity <= thresholds.0 && feasibility <= thresholds.1,
    })
}
