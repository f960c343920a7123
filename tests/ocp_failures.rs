//! A solve stopped by an evaluation error still returns the point it reached, with the
//! error and the status Invalid_Number_Detected, so that no computed work is lost.
use dmocc::ipopt::Status;
use dmocc::ocp::criteria::{Context, CostTerm, MinEffort};
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::solve::{solve, SolveOptions};
use dmocc::ocp::variables::{GradientSink, HessianSink};
use dmocc::ocp::{Criterion, Iterate};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// min_effort whose Hessian turns NaN from its fifth evaluation on.
#[derive(Debug, Default)]
struct BreaksLater {
    calls: AtomicUsize,
}

impl CostTerm for BreaksLater {
    fn name(&self) -> String {
        "breaks_later".into()
    }
    fn value(&self, ctx: &Context, it: &Iterate) -> f64 {
        MinEffort.value(ctx, it)
    }
    fn gradient(&self, ctx: &Context, it: &Iterate, sink: &mut dyn GradientSink) {
        MinEffort.gradient(ctx, it, sink)
    }
    fn hessian(&self, ctx: &Context, it: &Iterate, sink: &mut dyn HessianSink) {
        // The first call collects the sparsity, the next ones are Ipopt's.
        if self.calls.fetch_add(1, Ordering::SeqCst) >= 5 {
            struct Poison<'a>(&'a mut dyn HessianSink);
            impl HessianSink for Poison<'_> {
                fn add(&mut self, a: dmocc::ocp::Var, b: dmocc::ocp::Var, _v: f64) {
                    self.0.add(a, b, f64::NAN);
                }
            }
            MinEffort.hessian(ctx, it, &mut Poison(sink));
        } else {
            MinEffort.hessian(ctx, it, sink);
        }
    }
}

#[test]
fn an_evaluation_error_returns_the_last_good_point() {
    let mut p = index_finger_problem("min_effort", 10).unwrap();
    p.criterion = Criterion::single(Arc::new(BreaksLater::default()));
    let sol = solve(&p, None, &SolveOptions::default(), &mut |_, _| true).unwrap();
    println!("{} error {:?}", sol.status, sol.error);
    assert_eq!(sol.status, Status::InvalidNumberDetected);
    let message = sol.error.expect("the error is reported");
    assert!(
        message.contains("hessian_values") && message.contains("non-finite"),
        "{message}"
    );
    assert!(sol
        .trajectory
        .u
        .iter()
        .chain(&sol.trajectory.tau)
        .flatten()
        .all(|v| v.is_finite()));
    assert!(sol.objective.is_finite());
}
