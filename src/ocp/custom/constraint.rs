//! User-defined path and point constraints lower <= g(values at node n) <= upper, written
//! once over a generic scalar: NLP rows with Jacobian and Hessian contributions by
//! automatic differentiation.
use super::ad::{NodeFunction, Site};
use super::cost::{add_lower_triangle, NodeSelection};
use super::values::{NodeValues, Reads};
use crate::mechanics::scalar::Real;
use crate::ocp::iterate::Iterate;
use crate::ocp::problem::OptimalControlProblem;
use crate::ocp::variables::{HessianSink, Layout, Var};
use num_dual::{Dual64, HyperDual64};
use std::fmt::Debug;
use std::sync::Arc;

/// A vector function g(u_{n+o}, tau_{n+o}, t_n, x(u_{n+o})) of `rows()` components at
/// one node, written once for every scalar type `D`: its Jacobian and the Hessians of its
/// components come by automatic differentiation.
pub trait NodeConstraint: Debug + Send + Sync + 'static {
    /// A short name (for messages).
    fn name(&self) -> String;
    /// Which u and tau offsets the function reads (default: u_n only).
    fn reads(&self) -> Reads {
        Reads::node()
    }
    /// The number of components of g.
    fn rows(&self) -> usize;
    /// Writes g at the node's values into `out` (`rows()` entries).
    fn eval<D: Real>(&self, v: &NodeValues<'_, D>, out: &mut [D]);
}

#[derive(Debug)]
struct Constraint<T>(T);

impl<T: NodeConstraint> NodeFunction for Constraint<T> {
    fn name(&self) -> String {
        self.0.name()
    }
    fn reads(&self) -> Reads {
        self.0.reads()
    }
    fn rows(&self) -> usize {
        self.0.rows()
    }
    fn eval_f64(&self, v: &NodeValues<'_, f64>, out: &mut [f64]) {
        self.0.eval(v, out)
    }
    fn eval_dual(&self, v: &NodeValues<'_, Dual64>, out: &mut [Dual64]) {
        self.0.eval(v, out)
    }
    fn eval_hyper(&self, v: &NodeValues<'_, HyperDual64>, out: &mut [HyperDual64]) {
        self.0.eval(v, out)
    }
}

/// A user-defined constraint lower <= g_n <= upper (componentwise; lower = upper for an
/// equality) at every node where g is defined ([`CustomConstraint::path`]) or at the node
/// of one time ([`CustomConstraint::at_time`]). Reduced transcription only.
#[derive(Clone, Debug)]
pub struct CustomConstraint {
    function: Arc<dyn NodeFunction>,
    selection: NodeSelection,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl CustomConstraint {
    /// lower <= g_n <= upper at every node where g's values exist (a node whose local
    /// variables are all fixed, u_0 when fixed, is checked once instead).
    pub fn path(term: impl NodeConstraint, lower: Vec<f64>, upper: Vec<f64>) -> Self {
        CustomConstraint {
            function: Arc::new(Constraint(term)),
            selection: NodeSelection::Every,
            lower,
            upper,
        }
    }

    /// lower <= g_n <= upper at the node of time t (a via-point: lower = upper).
    pub fn at_time(term: impl NodeConstraint, t: f64, lower: Vec<f64>, upper: Vec<f64>) -> Self {
        CustomConstraint {
            function: Arc::new(Constraint(term)),
            selection: NodeSelection::AtTime(t),
            lower,
            upper,
        }
    }

    /// g = target at the node of time t.
    pub fn equal_at_time(term: impl NodeConstraint, t: f64, target: Vec<f64>) -> Self {
        Self::at_time(term, t, target.clone(), target)
    }

    /// The function's name.
    pub fn name(&self) -> String {
        self.function.name()
    }

    /// Where the constraint applies.
    pub fn selection(&self) -> NodeSelection {
        self.selection
    }

    /// (lower, upper) bounds, one per component.
    pub fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lower, &self.upper)
    }

    /// g at node n of `it` (n must be a node where g is defined).
    pub fn value_at(&self, problem: &OptimalControlProblem, it: &Iterate, node: usize) -> Vec<f64> {
        Site::new(&problem.system, it, node, self.function.reads()).value(&*self.function)
    }

    /// The nodes at which the constraint applies on the problem's grid.
    pub fn nodes(
        &self,
        problem: &OptimalControlProblem,
    ) -> Result<std::ops::RangeInclusive<usize>, String> {
        self.selection
            .nodes(&self.function.reads(), problem.intervals, problem.dt())
    }

    /// Checks the bounds and the nodes against the problem.
    pub fn check(&self, problem: &OptimalControlProblem) -> Result<(), String> {
        let name = self.function.name();
        let rows = self.function.rows();
        if self.lower.len() != rows || self.upper.len() != rows {
            return Err(format!(
                "custom constraint `{name}`: has {rows} components but {} lower and {} upper bounds (give one of each per component)",
                self.lower.len(),
                self.upper.len()
            ));
        }
        if let Some(r) = (0..rows).find(|&r| {
            self.lower[r].is_nan() || self.upper[r].is_nan() || self.lower[r] > self.upper[r]
        }) {
            return Err(format!(
                "custom constraint `{name}`: component {r} has lower {} > upper {} (need lower <= upper)",
                self.lower[r], self.upper[r]
            ));
        }
        self.nodes(problem)
            .map(|_| ())
            .map_err(|e| format!("custom constraint `{name}`: {e}"))
    }
}

/// The rows of one custom constraint at one node.
#[derive(Clone, Debug)]
pub(crate) struct CustomRows {
    pub constraint: usize,
    pub node: usize,
    pub first_row: usize,
    pub count: usize,
}

/// Lays out the rows of the problem's custom constraints from `first_row`; a node whose
/// local variables are all fixed is checked at `start` instead (an error when violated).
/// Returns the rows and the next free row.
pub(crate) fn layout_rows(
    problem: &OptimalControlProblem,
    layout: &Layout,
    start: &Iterate,
    first_row: usize,
) -> Result<(Vec<CustomRows>, usize), String> {
    let mut rows = Vec::new();
    let mut row = first_row;
    for (c, con) in problem.custom_constraints.iter().enumerate() {
        con.check(problem)?;
        let reads = con.function.reads();
        let count = con.function.rows();
        for node in con.nodes(problem)? {
            let vars = reads.variables(node, layout.dofs);
            if vars.iter().all(|v: &Var| layout.index(*v).is_none()) {
                let g = con.value_at(problem, start, node);
                if let Some(r) = (0..count)
                    .find(|&r| !(g[r] >= con.lower[r] - 1e-12 && g[r] <= con.upper[r] + 1e-12))
                {
                    return Err(format!(
                        "custom constraint `{}`: at node {node} every value it reads is fixed and component {r} = {} lies outside [{}, {}] (change the fixed initial configuration or the bounds)",
                        con.name(), g[r], con.lower[r], con.upper[r]
                    ));
                }
                continue;
            }
            rows.push(CustomRows {
                constraint: c,
                node,
                first_row: row,
                count,
            });
            row += count;
        }
    }
    Ok((rows, row))
}

fn site<'a>(problem: &'a OptimalControlProblem, r: &CustomRows, it: &Iterate) -> Site<'a> {
    let con = &problem.custom_constraints[r.constraint];
    Site::new(&problem.system, it, r.node, con.function.reads())
}

/// Writes g_n into the rows (unscaled).
pub(crate) fn residuals(
    problem: &OptimalControlProblem,
    rows: &[CustomRows],
    it: &Iterate,
    g: &mut [f64],
) {
    for r in rows {
        let v = site(problem, r, it).value(&*problem.custom_constraints[r.constraint].function);
        g[r.first_row..r.first_row + r.count].copy_from_slice(&v);
    }
}

/// Writes the bounds of the rows.
pub(crate) fn bounds(
    problem: &OptimalControlProblem,
    rows: &[CustomRows],
    g_l: &mut [f64],
    g_u: &mut [f64],
) {
    for r in rows {
        let con = &problem.custom_constraints[r.constraint];
        g_l[r.first_row..r.first_row + r.count].copy_from_slice(&con.lower);
        g_u[r.first_row..r.first_row + r.count].copy_from_slice(&con.upper);
    }
}

/// Emits (row, variable, dg/dvar) of every local variable of every row, in a fixed order.
pub(crate) fn emit_jacobian(
    problem: &OptimalControlProblem,
    rows: &[CustomRows],
    it: &Iterate,
    emit: &mut dyn FnMut(usize, Var, f64),
) {
    for r in rows {
        let s = site(problem, r, it);
        let jac = s.jacobian(&*problem.custom_constraints[r.constraint].function);
        for k in 0..r.count {
            for (j, var) in s.vars.iter().enumerate() {
                emit(r.first_row + k, *var, jac[(k, j)]);
            }
        }
    }
}

/// Adds sum_k lambda_k d^2 g_k/dz dz of every row group (the lower triangle of each node's
/// local block).
pub(crate) fn add_hessian(
    problem: &OptimalControlProblem,
    rows: &[CustomRows],
    it: &Iterate,
    lambda: &[f64],
    sink: &mut dyn HessianSink,
) {
    for r in rows {
        let s = site(problem, r, it);
        let h = s.hessian(
            &*problem.custom_constraints[r.constraint].function,
            &lambda[r.first_row..r.first_row + r.count],
        );
        add_lower_triangle(&s, &h, sink);
    }
}

/// The largest violation of the custom constraints at the iterate (0: all hold).
pub fn custom_violation(problem: &OptimalControlProblem, it: &Iterate) -> f64 {
    let mut worst = 0.0f64;
    for con in &problem.custom_constraints {
        let Ok(nodes) = con.nodes(problem) else {
            continue;
        };
        for node in nodes {
            let g = con.value_at(problem, it, node);
            for (r, v) in g.iter().enumerate() {
                worst = worst.max((con.lower[r] - v).max(v - con.upper[r]).max(0.0));
            }
        }
    }
    worst
}
