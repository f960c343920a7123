//! Reports: solution files, tables and figures.
pub mod muscle_solution;
pub mod solution_file;

pub use solution_file::{SolutionFile, SolutionFileError};
pub mod figures;
pub mod html;
pub mod model_data;
pub mod png;
pub mod quality_summary;
pub mod spiral;
pub mod tables;

pub use figures::FigureError;
pub use html::{
    all_figures, report, report_with_omissions, write_all_figures, write_comparison, write_figures,
    Figures, ReportError, Written,
};
pub use spiral::{spiral_metrics, SpiralError, SpiralMetrics};
pub use tables::{cross_table, table2};
