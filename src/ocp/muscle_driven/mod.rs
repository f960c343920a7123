//! Muscle-driven DMOCC: the joint torques of a torque problem are the net torques of a
//! [`crate::actuation::MuscleSet`] (plus optional reserves), evaluated as discrete forces
//! at the interval midpoints; activations are node states, excitations piecewise-constant
//! controls, the activation dynamics hold by the midpoint rule and a_0 = e_0.
//!
//! [`MuscleDrivenNlp`] wraps a torque transcription unchanged, the reduced
//! [`crate::ocp::Transcription`] or the redundant
//! [`crate::ocp::redundant::RedundantTranscription`] ([`Skeleton`]): its torques tau_n stay
//! variables and are tied to the muscles by the rows
//! tau_n - sum_m r_m F_m(u_{n+1/2}, du_n, a_{n+1/2}) - rho_n = 0, with u_n the joint
//! angles (on the redundant transcription read back from the directors, u_n = theta(q_n)).
pub mod criteria;
pub mod finger;
pub mod layout;
pub mod nlp;
pub mod problem;
pub mod skeleton;
pub mod solve;
pub mod state;
pub mod validity;

pub use layout::MuscleLayout;
pub use nlp::MuscleDrivenNlp;
pub use problem::{MuscleDrivenProblem, MuscleQuantity, MuscleTerm, Reserves};
pub use skeleton::Skeleton;
pub use solve::{default_start, solve_muscle_driven, solve_muscle_driven_with, MuscleSolution};
pub use state::MuscleState;
