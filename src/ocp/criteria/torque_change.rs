//! Minimum torque change (Uno, Kawato and Suzuki 1989):
//! J = 1/2 dt sum_{n=0}^{N-2} |(tau_{n+1} - tau_n)/dt|^2.
use super::{Context, CostTerm};
use crate::ocp::iterate::Iterate;
use crate::ocp::variables::{GradientSink, HessianSink, Var};

/// Minimum torque change.
#[derive(Clone, Copy, Debug, Default)]
pub struct MinTorqueChange;

impl CostTerm for MinTorqueChange {
    /// A sum over nodes of torques, joint coordinates one by one or one body point: no
    /// coupling between branches.
    fn coupling(&self) -> super::TermCoupling {
        super::TermCoupling::RootPaths
    }
    fn name(&self) -> String {
        "min_torque_change".into()
    }

    fn value(&self, _ctx: &Context, it: &Iterate) -> f64 {
        let s: f64 = it
            .tau
            .windows(2)
            .map(|w| {
                w[1].iter()
                    .zip(&w[0])
                    .map(|(b, a)| (b - a) * (b - a))
                    .sum::<f64>()
            })
            .sum();
        0.5 * s / it.dt
    }

    /// dJ/dtau_n = (2 tau_n - tau_{n-1} - tau_{n+1})/dt (missing neighbours omitted).
    fn gradient(&self, _ctx: &Context, it: &Iterate, sink: &mut dyn GradientSink) {
        for n in 0..it.tau.len().saturating_sub(1) {
            for i in 0..it.tau[n].len() {
                let diff = (it.tau[n + 1][i] - it.tau[n][i]) / it.dt;
                sink.add(Var::Tau(n + 1, i), diff);
                sink.add(Var::Tau(n, i), -diff);
            }
        }
    }

    /// Each difference adds [\[1, -1\], \[-1, 1\]]/dt on (tau_n, tau_{n+1}).
    fn hessian(&self, _ctx: &Context, it: &Iterate, sink: &mut dyn HessianSink) {
        for n in 0..it.tau.len().saturating_sub(1) {
            for i in 0..it.tau[n].len() {
                sink.add(Var::Tau(n, i), Var::Tau(n, i), 1.0 / it.dt);
                sink.add(Var::Tau(n + 1, i), Var::Tau(n + 1, i), 1.0 / it.dt);
                sink.add(Var::Tau(n + 1, i), Var::Tau(n, i), -1.0 / it.dt);
            }
        }
    }
}
