//! Discrete mechanics of constrained rigid multibody systems: the model, its equations of
//! motion and their forward simulation.
//!
//! # The model
//!
//! A system ([`MultibodySystem`]) is a tree of rigid bodies on a fixed base. Body k is
//! written in the director (rotationless) formulation ([`body`]): its configuration is
//! q_k = (phi_k, d1_k, d2_k, d3_k) in R^12, the centre of mass and three body-fixed
//! orthonormal directors along its principal axes, with the constant mass matrix
//! M_k = diag(m I3, E_1 I3, E_2 I3, E_3 I3) (E_I the principal values of the Euler tensor
//! E = 1/2 tr(J) I - J), so that T = 1/2 qdot^T M qdot and the gravitational potential
//! V(q) = -sum_k m_k g . phi_k is linear in q. A body comes from a [`Shape`] (cylinder,
//! cone, box, sphere) and a density or mass ([`Matter`]), or from given
//! [`MassProperties`].
//!
//! Joints ([`JointKind`]) are holonomic constraints g(q) = 0 ([`constraints`]): the six
//! internal ones of every body (orthonormal directors), then per joint the coincidence of
//! the joint points (3 rows) and, about the joint's axes, 2 more rows for a revolute joint,
//! 1 for a universal one, 3 for a fixed one, none for a spherical or free one. The
//! generalised coordinates u (a revolute angle, two universal angles, a spherical
//! rotation vector, a free joint's translation and rotation vector) give the nodal
//! reparametrisation q = F(u) ([`kinematics`]) with g(F(u)) = 0 exactly; its Jacobian
//! P = DF(u) spans the null space of Dg, and [`NodalKinematics`] holds q, DF and the
//! contractions of D^2F and D^3F at one node, exactly (from the world joint axes for
//! revolute, universal and fixed trees; by hyper-dual numbers otherwise). Optional linear
//! joint springs and dampers ([`JointSprings`]) add f = -K (u - u_rest) - C udot.
//!
//! # The discrete equations
//!
//! The midpoint discrete Lagrangian ([`discrete_lagrangian`]) on a step dt is
//! L_d(q_a, q_b) = dt \[1/2 ((q_b - q_a)/dt)^T M ((q_b - q_a)/dt) - V((q_a + q_b)/2)\].
//! With q_n = F(u_n), P_n = DF(u_n) and tau_n the generalised force on the interval
//! \[t_n, t_{n+1}\], the reduced forced discrete Euler-Lagrange equations at the interior
//! nodes ([`equations_of_motion`]) are
//!
//! P_n^T \[D2 L_d(q_{n-1}, q_n) + D1 L_d(q_n, q_{n+1})\] + dt/2 (tau_{n-1} + tau_n) = 0,
//!
//! and the discrete Legendre transforms give the momenta conjugate to u,
//! pi_n^- = -P_n^T D1 L_d(q_n, q_{n+1}) - dt/2 tau_n and
//! pi_n^+ = P_n^T D2 L_d(q_{n-1}, q_n) + dt/2 tau_{n-1}; the DEL say pi_n^- = pi_n^+. The
//! energy E = 1/2 pi^T (P^T M P)^{-1} pi + V(F(u)) + V_s(u) is conserved to bounded
//! oscillation without forces ([`MultibodySystem::discrete_energy`]). The scheme is
//! symplectic, momentum-preserving for symmetries, time-reversible and of second order.
//!
//! # Building and simulating
//!
//! Build a system in code with [`builder::SystemBuilder`] (or from a scenario file, see
//! [`crate::scenario`]), then step it with [`simulate()`] from u_0 and pi_0 under given
//! torques; every step solves the DEL for u_{n+1} by Newton's method.
//!
//! ```
//! use dmocc::mechanics::builder::{SystemBuilder, BASE};
//! use dmocc::mechanics::{simulate, Matter, NewtonSettings, Shape};
//!
//! // A double pendulum of two 0.5 m rods, hinged about x.
//! let rod = Shape::Cylinder { length: 0.5, radius: 0.02 };
//! let mut b = SystemBuilder::new([0.0, 0.0, -9.81]);
//! let upper = b.body("upper", rod.clone(), Matter::Mass(1.0)).unwrap();
//! let lower = b.body("lower", rod, Matter::Mass(1.0)).unwrap();
//! b.revolute("shoulder", BASE, upper, [1.0, 0.0, 0.0]);
//! b.revolute("elbow", upper, lower, [1.0, 0.0, 0.0]);
//! let system = b.build().unwrap();
//! // 24 director coordinates, 22 constraints, 2 degrees of freedom.
//! assert_eq!((system.coordinates(), system.constraint_count(), system.dofs()), (24, 22, 2));
//!
//! // 200 unforced steps of 10 ms from rest at 60 and -30 degrees.
//! let u0 = [60f64.to_radians(), -30f64.to_radians()];
//! let torques = vec![vec![0.0; 2]; 200];
//! let t = simulate(&system, 0.01, &u0, &[0.0; 2], &torques, &NewtonSettings::default()).unwrap();
//! let energy = |n: usize| system.discrete_energy(&t.u[n], &t.momentum[n]);
//! // The variational integrator keeps the energy within a small band.
//! let drift = (0..=200).map(|n| (energy(n) - energy(0)).abs()).fold(0.0, f64::max);
//! assert!(drift < 1e-2 * energy(0).abs().max(1.0), "{drift}");
//! ```
pub mod body;
pub mod body_point;
pub mod builder;
pub mod constraints;
pub mod discrete_lagrangian;
pub mod equations_of_motion;
pub mod joint;
pub mod kinematics;
pub mod models;
pub mod nodal;
pub mod scalar;
#[cfg(test)]
mod separable;
pub mod shape;
pub mod simulate;
pub mod system;
mod tree_derivatives;

pub use body::RigidBody;
pub use body_point::BodyPoint;
pub use discrete_lagrangian::MidpointLagrangian;
pub use equations_of_motion::{Neighbourhood, ReducedDynamics, ReducedTerm, TermDerivatives};
pub use joint::{Joint, JointKind};
pub use nodal::NodalKinematics;
pub use shape::{MassProperties, Matter, Shape};
pub use simulate::{simulate, NewtonSettings, SimulationError, Trajectory};
pub use system::{CoordinateCoupling, JointSprings, MultibodySystem, SystemError};
