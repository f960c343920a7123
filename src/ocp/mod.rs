//! DMOCC: discrete mechanics and optimal control for constrained systems.
//!
//! # The problem
//!
//! An [`OptimalControlProblem`] is a multibody system ([`crate::mechanics`]) moved over
//! \[0, T\] on N intervals of dt = T/N by piecewise constant generalised forces tau_n
//! (n = 0..N-1, one per degree of freedom: joint torques, or forces on a free joint's
//! translations). It asks for the nodes u_0..u_N and the torques that minimise a
//! criterion J subject to
//!
//! - the reduced forced discrete Euler-Lagrange equations at n = 1..N-1,
//!   P_n^T \[D2 L_d(q_{n-1}, q_n) + D1 L_d(q_n, q_{n+1})\] + dt/2 (tau_{n-1} + tau_n) = 0
//!   (with joint springs and dampers when the system has them);
//! - the boundary momenta: pi_0^- = given (rest: 0) and pi_N^+ = given, or free
//!   ([`OptimalControlProblem::initial_momentum`], `final_momentum`); u_0 given or free;
//! - the target ([`Target`]): body points at given positions, a final configuration, or
//!   a body's final orientation;
//! - bounds on u_n and tau_n, workspace path constraints lower <= a . x(u_n) <= upper
//!   ([`PathConstraint`]), and the per-step bound |u_{n+1,i} - u_{n,i}| <= Delta on
//!   rotational coordinates ([`OptimalControlProblem::max_step`]).
//!
//! The criteria ([`criteria`], by name in [`CRITERION_NAMES`], or weighted sums): minimum
//! effort dt sum |tau_n|^2, torque change 1/2 dt sum |(tau_{n+1} - tau_n)/dt|^2, kinetic
//! energy 1/2 dt sum pi_n^T (P^T M P)^{-1} pi_n, the jerk dt sum |j_n|^2 of a body point
//! (third differences with rest nodes; or interior only), the angular jerk of u. A new
//! criterion implements [`CostTerm`] (value, gradient and Hessian through the sinks of
//! [`variables`]).
//!
//! # The transcriptions
//!
//! - [`Transcription`] (reduced, the default): variables u_n and tau_n, q_n = F(u_n), so
//!   the constraints hold exactly on the constraint manifold; exact sparse Jacobian and
//!   Hessian of the Lagrangian from the nodal kinematics. min_jerk lifts its third
//!   differences into variables ([`lifted_jerk`]).
//! - [`redundant::RedundantTranscription`]: variables q_n (director coordinates) and
//!   tau_n, the rows g(q_n) = 0 and the DEL premultiplied by the director-built null space
//!   P(q_n) (the paper's eq. (4)); its controls act through P: body torques at spherical
//!   and free joints. It takes effort, torque change and jerk criteria, one point target,
//!   an orientation target or none, no path constraints, no springs, a fixed u_0.
//!
//! Both are handed to Ipopt scaled by the problem's own magnitudes (a reference torque,
//! length and objective scale, [`ScalingFactors`]), so its tolerances are relative.
//!
//! # Building and solving
//!
//! [`builder::ProblemBuilder`] sets everything a scenario file can say (a scenario file
//! gives the same problem through [`crate::scenario::load`]);
//! [`OptimalControlProblem::solve`] solves it with [`solve::SolveOptions`] (one start or a
//! multi-start, the transcription, Ipopt settings); [`solve::solve`] takes a start and a
//! progress closure; [`refine::refine`] re-solves on 2N, 4N, ... until the objective and
//! the quality section settle; [`muscle_driven`] drives the torques by muscles.
//!
//! # Reading a solution
//!
//! [`solve::OcpSolution`] holds Ipopt's status, the objective, iterations, times, the
//! trajectory ([`Iterate`]: u_n, tau_n, q_n = F(u_n)), the multi-start summary and the
//! discretisation-quality section ([`Quality`]: work-energy balance, largest steps,
//! windowed replay, warnings, `resolved`). [`solution`] reads off, for either
//! transcription: [`solve::OcpSolution::times`], `coordinates`, `torques`, `momenta`
//! (conjugate to u), `energies` (kinetic, potential, total, work), `point_positions`,
//! `orientations`, or everything at once with [`solve::OcpSolution::report`];
//! [`crate::report::SolutionFile`] writes it as `solution.json`.
//!
//! ```
//! use dmocc::mechanics::builder::{SystemBuilder, BASE};
//! use dmocc::mechanics::{Matter, Shape};
//! use dmocc::ocp::builder::ProblemBuilder;
//! use dmocc::ocp::solve::SolveOptions;
//!
//! // A 0.5 m rod hinged about x, turned from hanging (-90 deg) to horizontal (0 deg) in
//! // 1 s, rest to rest, with the least torque change.
//! let mut b = SystemBuilder::new([0.0, 0.0, -9.81]);
//! let rod = b.body("rod", Shape::Cylinder { length: 0.5, radius: 0.02 }, Matter::Mass(1.0)).unwrap();
//! b.revolute("hinge", BASE, rod, [1.0, 0.0, 0.0]);
//! let problem = ProblemBuilder::new(b.build().unwrap(), 1.0, 12)
//!     .initial_deg(&[-90.0])
//!     .final_configuration_deg(&[0.0])
//!     .criterion("min_torque_change")
//!     .build()
//!     .unwrap();
//! let solution = problem.solve(&SolveOptions::default()).unwrap();
//! assert!(solution.status.is_success());
//! let r = solution.report(&problem);
//! assert_eq!(r.t.len(), 13);
//! assert!((r.u[12][0] - 0.0).abs() < 1e-9); // the target
//! assert!(r.momenta[0][0].abs() < 1e-9 && r.momenta[12][0].abs() < 1e-9); // rest
//! // The work of the torque raised the rod: E_N - E_0 = W_N to the quality's balance.
//! let e = &r.energies;
//! assert!((e.total[12] - e.total[0] - e.work[12]).abs() < 0.05 * e.work[12].abs());
//! ```
pub mod builder;
pub mod checks;
pub mod criteria;
pub mod custom;
pub mod index_finger;
pub mod initial_guess;
pub mod iterate;
pub mod kkt_check;
pub mod lifted_jerk;
pub mod multipliers;
pub mod multistart;
pub mod muscle_driven;
mod null_space_derivatives;
pub mod numbers;
pub mod problem;
pub mod quality;
pub mod redundant;
pub mod refine;
pub mod rotation_steps;
pub mod solution;
pub mod solve;
pub mod transcription;
pub mod variables;

pub use criteria::{criterion_by_name, CostTerm, Criterion, CRITERION_NAMES, PAPER_CRITERIA};
pub use iterate::Iterate;
pub use problem::{
    InitialConfiguration, OptimalControlProblem, PathConstraint, ProblemError, Target,
};
pub use quality::{Quality, Thresholds};
pub use transcription::{ScalingFactors, Transcription};
pub use variables::{Layout, Var};
