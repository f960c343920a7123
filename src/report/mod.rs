//! Reports: solution files, tables and figures.
pub mod solution_file;

pub use solution_file::{SolutionFile, SolutionFileError};
pub mod figures;
pub mod html;
pub mod model_data;
pub mod png;
pub mod spiral;
pub mod tables;

pub use figures::FigureError;
pub use html::{report, write_comparison, write_figures, ReportError};
pub use spiral::{spiral_metrics, SpiralError, SpiralMetrics};
pub use tables::{cross_table, table2};
