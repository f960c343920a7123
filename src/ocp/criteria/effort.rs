//! Minimum control effort: J = dt sum_{n=0}^{N-1} tau_n . tau_n (every interval's torque
//! counts; the paper sums from n = 1).
use super::{Context, CostTerm};
use crate::ocp::iterate::Iterate;
use crate::ocp::variables::{GradientSink, HessianSink, Var};

/// Minimum control effort.
#[derive(Clone, Copy, Debug, Default)]
pub struct MinEffort;

impl CostTerm for MinEffort {
    /// A sum over nodes of torques, joint coordinates one by one or one body point: no
    /// coupling between branches.
    fn coupling(&self) -> super::TermCoupling {
        super::TermCoupling::RootPaths
    }
    fn name(&self) -> String {
        "min_effort".into()
    }

    fn value(&self, _ctx: &Context, it: &Iterate) -> f64 {
        it.dt * it.tau.iter().flatten().map(|t| t * t).sum::<f64>()
    }

    /// dJ/dtau_n = 2 dt tau_n.
    fn gradient(&self, _ctx: &Context, it: &Iterate, sink: &mut dyn GradientSink) {
        for (n, tau) in it.tau.iter().enumerate() {
            for (i, t) in tau.iter().enumerate() {
                sink.add(Var::Tau(n, i), 2.0 * it.dt * t);
            }
        }
    }

    /// d^2J/dtau_n^2 = 2 dt I.
    fn hessian(&self, _ctx: &Context, it: &Iterate, sink: &mut dyn HessianSink) {
        for (n, tau) in it.tau.iter().enumerate() {
            for i in 0..tau.len() {
                sink.add(Var::Tau(n, i), Var::Tau(n, i), 2.0 * it.dt);
            }
        }
    }
}
