//! Reports: solution files, tables, figures and the HTML report, for any model.
//!
//! # What is written
//!
//! - [`SolutionFile`] (`solution.json`, [`solution_file`]): a solved problem with
//!   everything the figures need: the time grid, u_n, tau_n, the momenta conjugate to u and
//!   the energies, the paths of the target points and of the body points the scenario
//!   names, every body's skeleton at every node ([`model_data`]), every criterion's value,
//!   the residuals, the multi-start summary, Ipopt's history and the quality section. Its
//!   numbers read back bit for bit; a malformed file fails with the field named.
//! - [`tables`]: the cross table (every solution under every criterion) and, when the
//!   scenario asks for the log-spiral comparison ([`spiral`]), the paper's Table 2
//!   analogue.
//! - [`figures`]: joint coordinates and torques (one panel per coordinate, units by kind),
//!   energies, point paths in the projections that show them, snapshots and animations of
//!   all bodies, convergence, the quality figures, the muscle figures; each an SVG
//!   ([`png`] rasterises them).
//! - [`html`]: `report.html` with the tables and every figure inlined;
//!   [`write_comparison`] writes what can be drawn and lists what was left out, with the
//!   reason ([`Written::omitted`]), instead of failing as a whole.
//!
//! # From a solution to a report
//!
//! ```
//! use dmocc::mechanics::builder::{SystemBuilder, BASE};
//! use dmocc::mechanics::{Matter, Shape};
//! use dmocc::ocp::builder::ProblemBuilder;
//! use dmocc::ocp::solve::SolveOptions;
//! use dmocc::report::SolutionFile;
//!
//! let mut b = SystemBuilder::new([0.0, 0.0, -9.81]);
//! let rod = b.body("rod", Shape::Cylinder { length: 0.5, radius: 0.02 }, Matter::Mass(1.0)).unwrap();
//! b.revolute("hinge", BASE, rod, [1.0, 0.0, 0.0]);
//! let problem = ProblemBuilder::new(b.build().unwrap(), 1.0, 8)
//!     .initial_deg(&[-90.0])
//!     .final_point(rod, [0.0, 0.5, 0.0], [0.0, 0.5, 0.0]) // the rod's end, horizontal
//!     .criterion("min_effort")
//!     .build()
//!     .unwrap();
//! let solution = problem.solve(&SolveOptions::default()).unwrap();
//! let residuals = dmocc::ocp::checks::residuals_in(&problem, solution.transcription, &solution.trajectory).unwrap();
//! let file = SolutionFile::new("rod", &problem, &solution, &["hinge".to_string()], residuals);
//! assert_eq!((file.t.len(), file.points.len(), file.bodies.len()), (9, 1, 1));
//! let dir = std::env::temp_dir().join(format!("dmocc-report-doc-{}", std::process::id()));
//! let written = dmocc::report::write_comparison(&dir, "rod", &[], &[file]).unwrap();
//! assert!(dir.join("report.html").exists() && dir.join("joint_torques.svg").exists());
//! println!("left out: {:?}", written.omitted);
//! std::fs::remove_dir_all(&dir).unwrap();
//! ```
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
