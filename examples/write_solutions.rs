//! Solves the four paper criteria for the index finger and writes their solution files
//! (development aid for the report layer).
//!
//! `cargo run --release --example write_solutions -- [DIR] [N] [STARTS]`
//! (defaults /tmp/dmocc-sols, 50, 1).
use dmocc::ocp::checks::residuals;
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::solve::{solve, SolveOptions};
use dmocc::ocp::{Transcription, PAPER_CRITERIA};
use dmocc::report::SolutionFile;
use std::path::PathBuf;

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().unwrap_or_else(|| "/tmp/dmocc-sols".into()));
    let n: usize = args.next().map(|s| s.parse().unwrap()).unwrap_or(50);
    let starts: usize = args.next().map(|s| s.parse().unwrap()).unwrap_or(1);
    std::fs::create_dir_all(&dir).unwrap();
    let joints: Vec<String> = ["alpha", "beta", "gamma"].map(String::from).to_vec();
    let mut files = Vec::new();
    for name in PAPER_CRITERIA {
        let p = index_finger_problem(name, n).unwrap();
        let opts = SolveOptions {
            starts,
            ..SolveOptions::default()
        };
        let s = solve(&p, None, &opts, &mut |_, _| true).unwrap();
        let nlp = Transcription::new(p.clone(), &s.trajectory).unwrap();
        let r = residuals(&nlp, &s.trajectory);
        let file = SolutionFile::new("index_finger", &p, &s, &joints, r);
        let path = dir.join(format!("{name}.json"));
        file.write(&path).unwrap();
        files.push(file);
        println!(
            "{name}: {} obj {:.6e} iters {} {:.2}s -> {}",
            s.status,
            s.objective,
            s.iterations,
            s.solve_seconds,
            path.display()
        );
    }
    println!("{}", dmocc::report::table2(&files));
    println!("{}", dmocc::report::cross_table(&files));
    let parameters = vec![
        ("scenario".to_string(), "index_finger".to_string()),
        ("N".to_string(), n.to_string()),
        ("starts".to_string(), starts.to_string()),
    ];
    let written = dmocc::report::write_comparison(
        &dir.join("report"),
        "Index finger: four criteria",
        &parameters,
        &files,
    )
    .unwrap();
    for p in written {
        println!("wrote {}", p.display());
    }
}
