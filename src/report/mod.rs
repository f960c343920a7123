//! Reports: solution files, tables and figures.
pub mod solution_file;

pub use solution_file::{SolutionFile, SolutionFileError};
