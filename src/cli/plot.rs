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
        if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
        {
            say_err!(
                "error: {}: plot draws solution files (solution.json, as solve, compare and sweep write them), not a CSV table such as simulate's trajectory.csv",
                path.display()
            );
            return exit::INPUT;
        }
        match SolutionFile::read(path) {
            Ok(f) => files.push(f),
            Err(e) => {
                say_err!("error: {e}");
                return exit::INPUT;
            }
        }
    }
    // Two solutions of one criterion would write the same animation file: number them.
    let names: Vec<String> = files.iter().map(|f| f.criterion.clone()).collect();
    let mut drawn = files.clone();
    for (k, f) in drawn.iter_mut().enumerate() {
        let same = names.iter().filter(|n| **n == names[k]).count();
        if same > 1 {
            let nth = names[..k].iter().filter(|n| **n == names[k]).count() + 1;
            f.criterion = format!("{}_{nth}", names[k]);
        }
    }
    match dmocc::report::write_all_figures(&a.out, &drawn) {
        Ok(mut written) => {
            // The muscle-driven solutions' activations, forces, fibre lengths ... too.
            match super::muscles::write_figure_files(&a.out, &drawn) {
                Ok((_, paths)) => written.paths.extend(paths),
                Err((code, e)) => {
                    say_err!("error: {e}");
                    return code;
                }
            }
            if dmocc::report::tables::wants_spiral(&files) {
                say!("{}", dmocc::report::table2(&files));
            }
            say!("{}", dmocc::report::cross_table(&files));
            for p in &written.paths {
                say!("wrote {}", p.display());
            }
            for (figure, why) in &written.omitted {
                say_err!("note: {figure} left out: {why}");
            }
            if written.omitted.is_empty() {
                exit::SUCCESS
            } else {
                exit::REPORT_INCOMPLETE
            }
        }
        Err(e) => {
            say_err!("error: {e}");
            // A solution that cannot be drawn is bad input; a folder or file that cannot
            // be written is another failure.
            match e {
                dmocc::report::ReportError::Figure(
                    dmocc::report::FigureError::Field { .. }
                    | dmocc::report::FigureError::Spiral { .. },
                ) => exit::INPUT,
                _ => exit::OTHER,
            }
        }
    }
}
