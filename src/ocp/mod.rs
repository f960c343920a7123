//! DMOCC: discrete mechanics and optimal control for constrained systems.
//!
//! The reduced discrete equations of motion of a multibody system are the equality
//! constraints of a nonlinear program in the joint angles u_n and the joint torques tau_n;
//! [`Transcription`] hands it to Ipopt with exact sparse first and second derivatives.
pub mod builder;
pub mod checks;
pub mod criteria;
pub mod index_finger;
pub mod initial_guess;
pub mod iterate;
pub mod lifted_jerk;
pub mod muscle_driven;
pub mod numbers;
pub mod problem;
pub mod quality;
pub mod redundant;
pub mod refine;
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
