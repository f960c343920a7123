//! Discrete mechanics of constrained rigid multibody systems.
//!
//! Rigid bodies in the director formulation ([`body`]), joints as holonomic constraints
//! ([`joint`], [`constraints`]), trees of them ([`system`]), the nodal reparametrisation
//! q = F(u) ([`kinematics`]) with its exact derivatives ([`nodal`]), the midpoint discrete
//! Lagrangian ([`discrete_lagrangian`]), the reduced forced discrete Euler-Lagrange
//! equations and momenta ([`equations_of_motion`]) and forward simulation ([`simulate()`]).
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
pub use system::{JointSprings, MultibodySystem, SystemError};
