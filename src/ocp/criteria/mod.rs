//! Optimisation criteria: each a small term with exact gradient and Hessian.
//!
//! A criterion is a weighted sum of [`CostTerm`]s. A term writes its derivatives through
//! sinks in terms of [`Var`](crate::ocp::Var)s, so it knows nothing of the NLP's layout; it must add every
//! entry of its sparsity whatever its value (the sparsity is collected by calling
//! [`CostTerm::hessian`] once).
mod effort;
mod jerk;
mod kinetic_energy;
mod torque_change;

pub use effort::MinEffort;
pub use jerk::{point_jerks, stencils as jerk_stencils, MinAngularJerk, MinJerk};
pub use kinetic_energy::MinKineticEnergy;
pub use torque_change::MinTorqueChange;

use super::iterate::Iterate;
use super::variables::{GradientSink, HessianSink};
use crate::mechanics::{BodyPoint, MultibodySystem, ReducedDynamics};
use std::fmt::Debug;
use std::sync::Arc;

/// What a term may read besides the trajectory.
#[derive(Clone, Copy, Debug)]
pub struct Context<'a> {
    /// The system.
    pub system: &'a MultibodySystem,
    /// M, grad V and springs.
    pub dynamics: &'a ReducedDynamics,
}

/// The pairs of joint coordinates (i, j) on which a cost term's Hessian in u can be
/// non-zero.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TermCoupling {
    /// Coordinates on one root path of the tree
    /// ([`CoordinateCoupling::on_one_root_path`](crate::mechanics::CoordinateCoupling::on_one_root_path)): terms of torques, of coordinates one
    /// by one, of one body point, or sums of such over bodies.
    RootPaths,
    /// Coordinates below one joint on the base
    /// ([`CoordinateCoupling::same_component`](crate::mechanics::CoordinateCoupling::same_component)): terms through the reduced mass matrix's
    /// inverse (the kinetic energy from the discrete momenta), which couples the
    /// branches of one component but not separate components.
    Components,
    /// Any pair.
    All,
}

/// One cost term J(u, tau) of a criterion.
pub trait CostTerm: Debug + Send + Sync {
    /// The criterion's name, as in scenario files (`min_effort`, ...).
    fn name(&self) -> String;
    /// J at the iterate.
    fn value(&self, ctx: &Context, it: &Iterate) -> f64;
    /// Adds dJ/dvar to the sink.
    fn gradient(&self, ctx: &Context, it: &Iterate, sink: &mut dyn GradientSink);
    /// Adds d^2 J/dvar dvar' to the sink (see [`HessianSink`] for the convention).
    fn hessian(&self, ctx: &Context, it: &Iterate, sink: &mut dyn HessianSink);
    /// The body point of a rest-node jerk term (`min_jerk`), which the solver lifts (see
    /// [`crate::ocp::lifted_jerk`]); None for every other term.
    fn rest_jerk_point(&self) -> Option<&BodyPoint> {
        None
    }
    /// Which pairs of joint coordinates the term's Hessian can couple (see
    /// [`TermCoupling`]); the transcription hands Ipopt only those entries. The
    /// default, [`TermCoupling::All`], keeps every entry the term emits (a custom term
    /// may couple two branches, say the distance between two fingertips).
    fn coupling(&self) -> TermCoupling {
        TermCoupling::All
    }
    /// Whether the term applies to `problem` (its grid, its nodes); the message says why
    /// not. [`OptimalControlProblem::validate`](crate::ocp::OptimalControlProblem::validate)
    /// calls it. Every built-in term applies to every problem.
    fn check(&self, _problem: &crate::ocp::OptimalControlProblem) -> Result<(), String> {
        Ok(())
    }
}

/// A weighted sum of cost terms, sum_i w_i J_i.
#[derive(Clone, Debug)]
pub struct Criterion {
    /// (weight, term).
    pub terms: Vec<(f64, Arc<dyn CostTerm>)>,
}

impl Criterion {
    /// A single term of weight 1.
    pub fn single(term: Arc<dyn CostTerm>) -> Self {
        Criterion {
            terms: vec![(1.0, term)],
        }
    }

    /// The criterion's name: the term's, or `w1*a+w2*b` for a weighted sum.
    pub fn name(&self) -> String {
        if self.terms.len() == 1 && self.terms[0].0 == 1.0 {
            return self.terms[0].1.name();
        }
        self.terms
            .iter()
            .map(|(w, t)| format!("{w}*{}", t.name()))
            .collect::<Vec<_>>()
            .join("+")
    }

    /// sum_i w_i J_i.
    pub fn value(&self, ctx: &Context, it: &Iterate) -> f64 {
        self.terms.iter().map(|(w, t)| w * t.value(ctx, it)).sum()
    }
}

/// The names [`criterion_by_name`] knows.
pub const CRITERION_NAMES: [&str; 6] = [
    "min_effort",
    "min_torque_change",
    "min_kinetic_energy",
    "min_jerk",
    "min_angular_jerk",
    "min_jerk_interior",
];

/// The four criteria of the paper, in its order.
pub const PAPER_CRITERIA: [&str; 4] = [
    "min_effort",
    "min_torque_change",
    "min_kinetic_energy",
    "min_jerk",
];

/// A criterion term from its name; `point` is the body point of the Cartesian jerk
/// criteria (the fingertip). None for an unknown name or a jerk criterion without point.
pub fn criterion_by_name(name: &str, point: Option<&BodyPoint>) -> Option<Arc<dyn CostTerm>> {
    Some(match name {
        "min_effort" => Arc::new(MinEffort),
        "min_torque_change" => Arc::new(MinTorqueChange),
        "min_kinetic_energy" => Arc::new(MinKineticEnergy),
        "min_jerk" => Arc::new(MinJerk::with_rest_nodes(point?.clone())),
        "min_jerk_interior" => Arc::new(MinJerk::interior(point?.clone())),
        "min_angular_jerk" => Arc::new(MinAngularJerk),
        _ => return None,
    })
}
