//! User-defined cost terms: f(values at node n) written once over a generic scalar,
//! summed over the nodes with the quadrature weight dt, or taken at one node time.
use super::ad::{NodeFunction, Site};
use super::values::{NodeValues, Reads};
use crate::mechanics::scalar::Real;
use crate::ocp::criteria::{Context, CostTerm};
use crate::ocp::iterate::Iterate;
use crate::ocp::problem::OptimalControlProblem;
use crate::ocp::variables::{GradientSink, HessianSink};
use num_dual::{Dual64, HyperDual64};
use std::fmt::Debug;
use std::sync::Arc;

/// A scalar cost f(u_{n+o}, tau_{n+o}, t_n, x(u_{n+o})) at one node, written once for
/// every scalar type `D` (f64 and num-dual's dual and hyper-dual numbers): its gradient
/// and Hessian come by automatic differentiation.
///
/// ```
/// use dmocc::ocp::custom::{NodeCost, NodeValues, Reads, Real};
///
/// /// f = |tau_n|^2: summed with dt this is min_effort.
/// #[derive(Debug)]
/// struct Effort;
///
/// impl NodeCost for Effort {
///     fn name(&self) -> String {
///         "effort".into()
///     }
///     fn reads(&self) -> Reads {
///         Reads::torque()
///     }
///     fn eval<D: Real>(&self, v: &NodeValues<'_, D>) -> D {
///         v.tau().iter().fold(D::from(0.0), |s, &t| s + t * t)
///     }
/// }
/// ```
pub trait NodeCost: Debug + Send + Sync + 'static {
    /// A short name (the criterion's name is `custom:<name>`).
    fn name(&self) -> String;
    /// Which u and tau offsets the term reads (default: u_n only).
    fn reads(&self) -> Reads {
        Reads::node()
    }
    /// f at the node's values.
    fn eval<D: Real>(&self, v: &NodeValues<'_, D>) -> D;
}

#[derive(Debug)]
struct Cost<T>(T);

impl<T: NodeCost> NodeFunction for Cost<T> {
    fn name(&self) -> String {
        self.0.name()
    }
    fn reads(&self) -> Reads {
        self.0.reads()
    }
    fn rows(&self) -> usize {
        1
    }
    fn eval_f64(&self, v: &NodeValues<'_, f64>, out: &mut [f64]) {
        out[0] = self.0.eval(v);
    }
    fn eval_dual(&self, v: &NodeValues<'_, Dual64>, out: &mut [Dual64]) {
        out[0] = self.0.eval(v);
    }
    fn eval_hyper(&self, v: &NodeValues<'_, HyperDual64>, out: &mut [HyperDual64]) {
        out[0] = self.0.eval(v);
    }
}

/// Where a user-defined term applies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NodeSelection {
    /// Every node at which the term's values exist ([`Reads::defined_nodes`]).
    Every,
    /// The node at time t \[s\] (t must be a node time n dt, to 1e-9 dt).
    AtTime(f64),
}

impl NodeSelection {
    /// The nodes selected on a grid of `intervals` steps of `dt`, or why none is.
    pub fn nodes(
        &self,
        reads: &Reads,
        intervals: usize,
        dt: f64,
    ) -> Result<std::ops::RangeInclusive<usize>, String> {
        reads.check()?;
        let none = || {
            format!(
                "the values it reads (u offsets {:?}, torque offsets {:?}) exist at no node of a grid of {intervals} intervals",
                reads.u, reads.tau
            )
        };
        let defined = reads.defined_nodes(intervals).ok_or_else(none)?;
        let nodes = match *self {
            NodeSelection::Every => defined.clone(),
            NodeSelection::AtTime(t) => {
                let n = (t / dt).round();
                if !(t.is_finite() && (t - n * dt).abs() <= 1e-9 * dt && n >= 0.0) {
                    return Err(format!(
                        "t = {t} s is not a node time of the grid (dt = {dt} s): choose t = n dt with n in 0..={intervals}"
                    ));
                }
                let n = n as usize;
                n..=n
            }
        };
        if nodes.is_empty() || !(defined.contains(nodes.start()) && defined.contains(nodes.end())) {
            return Err(format!(
                "the values it reads (u offsets {:?}, torque offsets {:?}) exist at the nodes {defined:?} only, not at {nodes:?}",
                reads.u, reads.tau
            ));
        }
        Ok(nodes)
    }
}

/// A user-defined cost term: J = dt sum_n f_n over every node where f is defined
/// ([`CustomCost::sum`]), or J = f_n at the node of one time ([`CustomCost::at_time`]);
/// a [`CostTerm`] like the built-in criteria, with gradient and Hessian by automatic
/// differentiation, sparse by the nodes each f_n reads.
#[derive(Clone, Debug)]
pub struct CustomCost {
    function: Arc<dyn NodeFunction>,
    selection: NodeSelection,
}

impl CustomCost {
    /// J = dt sum_n f(values at n), over the nodes where f's values exist (a rectangle
    /// quadrature of the integral of f over [0, T]).
    pub fn sum(term: impl NodeCost) -> Self {
        CustomCost {
            function: Arc::new(Cost(term)),
            selection: NodeSelection::Every,
        }
    }

    /// J = f(values at the node of time t) (a via-point at an intermediate time).
    pub fn at_time(term: impl NodeCost, t: f64) -> Self {
        CustomCost {
            function: Arc::new(Cost(term)),
            selection: NodeSelection::AtTime(t),
        }
    }

    /// Where the term applies.
    pub fn selection(&self) -> NodeSelection {
        self.selection
    }

    /// (weight, node) of every f_n in J.
    fn weighted_nodes(&self, it: &Iterate) -> Vec<(f64, usize)> {
        let w = match self.selection {
            NodeSelection::Every => it.dt,
            NodeSelection::AtTime(_) => 1.0,
        };
        self.selection
            .nodes(&self.function.reads(), it.intervals(), it.dt)
            .map(|r| r.map(|n| (w, n)).collect())
            .unwrap_or_default()
    }
}

impl CostTerm for CustomCost {
    fn name(&self) -> String {
        format!("custom:{}", self.function.name())
    }

    /// J = sum_n w_n f_n.
    fn value(&self, ctx: &Context, it: &Iterate) -> f64 {
        let reads = self.function.reads();
        self.weighted_nodes(it)
            .into_iter()
            .map(|(w, n)| w * Site::new(ctx.system, it, n, reads.clone()).value(&*self.function)[0])
            .sum()
    }

    /// dJ/dz = sum_n w_n df_n/dz (local variables of node n).
    fn gradient(&self, ctx: &Context, it: &Iterate, sink: &mut dyn GradientSink) {
        let reads = self.function.reads();
        for (w, n) in self.weighted_nodes(it) {
            let site = Site::new(ctx.system, it, n, reads.clone());
            let jac = site.jacobian(&*self.function);
            for (j, var) in site.vars.iter().enumerate() {
                sink.add(*var, w * jac[(0, j)]);
            }
        }
    }

    /// d^2 J/dz dz = sum_n w_n d^2 f_n/dz dz: the lower triangle of each node's local block.
    fn hessian(&self, ctx: &Context, it: &Iterate, sink: &mut dyn HessianSink) {
        let reads = self.function.reads();
        for (w, n) in self.weighted_nodes(it) {
            let site = Site::new(ctx.system, it, n, reads.clone());
            let h = site.hessian(&*self.function, &[w]);
            add_lower_triangle(&site, &h, sink);
        }
    }

    fn check(&self, problem: &OptimalControlProblem) -> Result<(), String> {
        self.selection
            .nodes(&self.function.reads(), problem.intervals, problem.dt())
            .map(|_| ())
            .map_err(|e| format!("custom cost `{}`: {e}", self.function.name()))
    }
}

/// Adds the lower triangle (a >= b) of a site's local Hessian block.
pub(crate) fn add_lower_triangle(
    site: &Site<'_>,
    h: &nalgebra::DMatrix<f64>,
    sink: &mut dyn HessianSink,
) {
    for a in 0..site.vars.len() {
        for b in 0..=a {
            sink.add(site.vars[a], site.vars[b], h[(a, b)]);
        }
    }
}
