//! `dmocc plot`: figures and tables of any set of solution files.
use super::exit;
use dmocc::report::SolutionFile;
use std::path::PathBuf;

/// Arguments of `dmocc plot`.
#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    /// Solution files (solution.json).
    #[arg(required = true)]
    solutions: Vec<PathBuf>,
    /// Output folder for the SVG figures.
    #[arg(long, default_value = "out/plots")]
    out: PathBuf,
}

/// Runs `dmocc plot`.
pub fn run(a: PlotArgs) -> u8 {
    let mut files = Vec::new();
    for path in &a.solutions {
        match SolutionFile::read(path) {
            Ok(f) => files.push(f),
            Err(e) => {
                eprintln!("error: {e}");
                return exit::INPUT;
            }
        }
    }
    match dmocc::report::write_figures(&a.out, &files) {
        Ok(paths) => {
            say!("{}", dmocc::report::table2(&files));
            say!("{}", dmocc::report::cross_table(&files));
            for p in paths {
                say!("wrote {}", p.display());
            }
            exit::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            exit::OTHER
        }
    }
}
