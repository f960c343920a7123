//! # dmocc — discrete mechanics and optimal control for constrained multibody systems
//!
//! Layers, each knowing only those below it:
//! - [`ipopt`]: the safe binding to the system's Ipopt (the only module with `unsafe`);
//! - [`mechanics`]: director rigid bodies, joints, null space, midpoint variational integrator;
//! - [`ocp`]: the DMOCC transcription of an optimal control problem into an Ipopt NLP;
//! - [`scenario`]: TOML scenario files, validated and converted into mechanics and OCP types;
//! - [`report`]: solution files, tables and figures.
//!
//! ## The model
//!
//! A system is a tree of rigid bodies ([`mechanics::RigidBody`], from a shape and a
//! density or mass) hanging from a fixed base by joints ([`mechanics::JointKind`]:
//! revolute, universal, spherical, fixed, free). Each body is written in the director
//! formulation, q_k = (phi_k, d1_k, d2_k, d3_k) in R^12 with a constant mass matrix; the
//! joints are holonomic constraints g(q) = 0. The generalised coordinates u (joint angles,
//! rotation vectors, free translations) give q = F(u) with g(F(u)) = 0 exactly, and
//! P = DF(u) is a discrete null space matrix.
//!
//! ## The transcription
//!
//! The motion is discretised by the midpoint discrete Lagrangian on N intervals of dt; the
//! reduced forced discrete Euler-Lagrange equations
//! P^T(q_n) \[D2 L_d(q_{n-1}, q_n) + D1 L_d(q_n, q_{n+1})\] + dt/2 (tau_{n-1} + tau_n) = 0
//! at the interior nodes, the boundary momenta and the targets are the equality
//! constraints of a sparse NLP in (u_n, tau_n) ([`ocp::Transcription`]; or in the director
//! coordinates, [`ocp::redundant::RedundantTranscription`]), solved by Ipopt with exact
//! sparse first and second derivatives. The canonical problem is documented number by
//! number in `docs/index_finger.md`.
//!
//! ## Building and solving a problem
//!
//! ```
//! use dmocc::mechanics::builder::{SystemBuilder, BASE};
//! use dmocc::mechanics::{Matter, Shape};
//! use dmocc::ocp::builder::ProblemBuilder;
//!
//! let rod = Shape::Cylinder { length: 0.5, radius: 0.02 };
//! let mut system = SystemBuilder::new([0.0, 0.0, -9.81]);
//! let upper = system.body("upper", rod.clone(), Matter::Mass(1.0)).unwrap();
//! let lower = system.body("lower", rod, Matter::Mass(1.0)).unwrap();
//! system.revolute("shoulder", BASE, upper, [1.0, 0.0, 0.0]);
//! system.spherical("elbow", upper, lower);
//! let problem = ProblemBuilder::new(system.build().unwrap(), 1.0, 20)
//!     .final_point(lower, [0.0, 0.5, 0.0], [0.0, 0.6, -0.5]) // the lower rod's end
//!     .torque_bounds(&[(-20.0, 20.0); 4])
//!     .criterion("min_torque_change")
//!     .build()
//!     .unwrap();
//! assert_eq!(problem.dofs(), 4); // one revolute angle, three rotation-vector components
//! // let solution = problem.solve(&dmocc::ocp::solve::SolveOptions::default())?;
//! ```
//!
//! ## Reading a solution
//!
//! [`ocp::solve::OcpSolution`] holds Ipopt's status, the objective, the iterations and the
//! trajectory ([`ocp::Iterate`]: u_n, tau_n and the nodal kinematics q_n = F(u_n));
//! [`ocp::solve::OcpSolution::report`] reads off the time grid, coordinates, torques,
//! momenta, energies, target paths, body orientations and the quality section for either
//! transcription ([`ocp::solution`]);
//! [`report::SolutionFile::new`] turns it into `solution.json`: the time grid, coordinates,
//! torques, momenta, energies, the paths of the target points, every body's skeleton at
//! every node, every criterion's value and the residual checks, which `dmocc plot` draws.
#![warn(missing_docs)]

pub mod actuation;
pub mod ipopt;
pub mod mechanics;
pub mod ocp;
pub mod report;
pub mod scenario;

/// The nalgebra version of the public types (`Vector3`, `Matrix3`, `DVector`, ...), so
/// that a user need not pin it by hand: `use dmocc::nalgebra::Vector3;`.
pub use nalgebra;

/// README's Rust examples, compiled and run as doc-tests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
