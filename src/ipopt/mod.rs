//! Safe binding to Ipopt's C interface (the only module of the crate with `unsafe`).
//!
//! Implement [`Problem`] for an NLP
//!
//! ```text
//! min f(x)   s.t.   g_L <= g(x) <= g_U,   x_L <= x <= x_U,
//! ```
//!
//! then call [`Solver::solve`]. The problem data are validated before any C
//! call; panics and non-finite values in the callbacks are caught at the FFI
//! boundary and returned as [`Error`]s. Solves are serialised by a
//! process-wide lock because Ipopt with MUMPS is not thread-safe.
//! [`check_derivatives`] compares a problem's derivatives with central
//! finite differences.

mod console;
mod derivative_check;
mod error;
mod ffi;
mod linear_solver;
mod problem;
mod scaled;
mod settings;
mod solver;
mod status;

pub use derivative_check::{
    check_derivatives, CheckSettings, DerivativeEntry, DerivativeKind, DerivativeReport,
    KindSummary,
};
pub use error::Error;
pub use linear_solver::{
    availability as linear_solver_availability, DMOCC as LINEAR_SOLVER_DMOCC, LINEAR_SOLVERS,
};
pub use problem::{Problem, Scaling};
pub use scaled::Scaled;
pub use settings::{DerivativeTest, MuStrategy, OptionValue, Settings};
pub use solver::{CallbackTime, CallbackTimes, IterationRecord, Solution, Solver};
pub use status::Status;
