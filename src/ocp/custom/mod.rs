//! User-defined cost terms and constraints without hand-written derivatives.
//!
//! A term is a function of the values at one node n, written once as a generic function
//! over the scalar type `D` ([`Real`]: `f64` or one of num-dual's dual numbers):
//!
//! - the joint coordinates u_{n+o} and torques tau_{n+o} for the offsets o it declares in
//!   [`Reads`] (default u_n only; `Reads { u: Some(-1..=1), .. }` for a central difference);
//! - the time t_n = n dt;
//! - body-point positions x(F(u_{n+o})) from the mechanics ([`NodeValues::point`]), and the
//!   director coordinates q = F(u) themselves ([`NodeValues::configuration_at`]), which the
//!   nodal reparametrisation evaluates in `D` like in `f64`.
//!
//! A cost f ([`NodeCost`]) enters the criterion as J = dt sum_n f_n over every node where
//! its values exist ([`CustomCost::sum`]) or as J = f_n at the node of one time t_n
//! ([`CustomCost::at_time`], a via-point); a constraint g ([`NodeConstraint`], any number
//! of components) enters the NLP as rows lower <= g_n <= upper at every node
//! ([`CustomConstraint::path`]) or at one node ([`CustomConstraint::at_time`]).
//!
//! With z the m local variables of node n, the derivatives are forward-mode automatic
//! differentiation: df/dz_j from f(z + eps e_j) in dual numbers (m evaluations) and
//! d^2 f/dz_j dz_k from f(z + eps1 e_j + eps2 e_k) in hyper-dual numbers (m (m + 1)/2
//! evaluations), exact to rounding. The gradient has entries at the local variables only
//! and the Hessian (of the criterion, or lambda . g of the Lagrangian) the local block
//! (z, z) of each node: a term reading u_n and tau_n adds the blocks (u_n, u_n),
//! (tau_n, u_n), (tau_n, tau_n) and nothing else.
//!
//! Both are reached from [`crate::ocp::builder::ProblemBuilder::custom_cost`] and
//! [`crate::ocp::builder::ProblemBuilder::custom_constraint`]. The reduced transcription
//! (and the lifted min_jerk and muscle-driven NLPs built on it) evaluates them; the
//! redundant transcription refuses them.
//!
//! ```
//! use dmocc::mechanics::builder::{SystemBuilder, BASE};
//! use dmocc::mechanics::{BodyPoint, Matter, Shape};
//! use dmocc::nalgebra::Vector3;
//! use dmocc::ocp::builder::ProblemBuilder;
//! use dmocc::ocp::custom::{CustomConstraint, CustomCost, NodeConstraint, NodeCost, NodeValues, Real};
//!
//! /// f = |x(u_n) - c(t_n)|^2: a body point tracking a reference path.
//! #[derive(Debug)]
//! struct Tracking {
//!     tip: BodyPoint,
//! }
//!
//! impl NodeCost for Tracking {
//!     fn name(&self) -> String {
//!         "tracking".into()
//!     }
//!     fn eval<D: Real>(&self, v: &NodeValues<'_, D>) -> D {
//!         let x = v.point(&self.tip);
//!         let c = Vector3::new(0.0, 0.5 * v.time.cos(), -0.5 * v.time.sin());
//!         (0..3).fold(D::from(0.0), |s, i| s + (x[i] - c[i]).powi(2))
//!     }
//! }
//!
//! /// g = x(u_n): the point's position (a via-point when held equal to a target).
//! #[derive(Debug)]
//! struct Position {
//!     tip: BodyPoint,
//! }
//!
//! impl NodeConstraint for Position {
//!     fn name(&self) -> String {
//!         "position".into()
//!     }
//!     fn rows(&self) -> usize {
//!         3
//!     }
//!     fn eval<D: Real>(&self, v: &NodeValues<'_, D>, out: &mut [D]) {
//!         let x = v.point(&self.tip);
//!         out.copy_from_slice(x.as_slice());
//!     }
//! }
//!
//! let rod = Shape::Cylinder { length: 0.5, radius: 0.02 };
//! let mut system = SystemBuilder::new([0.0, 0.0, -9.81]);
//! let upper = system.body("upper", rod, Matter::Mass(1.0)).unwrap();
//! system.revolute("shoulder", BASE, upper, [1.0, 0.0, 0.0]);
//! let system = system.build().unwrap();
//! let tip = BodyPoint::new(&system, 0, &Vector3::new(0.0, 0.5, 0.0));
//! let problem = ProblemBuilder::new(system, 1.0, 20)
//!     .custom_cost(10.0, CustomCost::sum(Tracking { tip: tip.clone() }))
//!     .custom_constraint(CustomConstraint::equal_at_time(
//!         Position { tip },
//!         0.5,
//!         vec![0.0, 0.5 * 0.5f64.cos(), -0.5 * 0.5f64.sin()],
//!     ))
//!     .build()
//!     .unwrap();
//! assert_eq!(problem.criterion.name(), "1*min_effort+10*custom:tracking");
//! ```
mod ad;
mod constraint;
mod cost;
mod values;

pub(crate) use constraint::{
    add_hessian, bounds, emit_jacobian, layout_rows, residuals, CustomRows,
};
pub use constraint::{custom_violation, CustomConstraint, NodeConstraint};
pub use cost::{CustomCost, NodeCost, NodeSelection};
pub use values::{NodeValues, Reads};

/// The scalar type of a term: `f64` or a dual number over `f64`.
pub use crate::mechanics::scalar::Real;
