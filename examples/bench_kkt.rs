//! Solve time with dmocc's own KKT solver (`linear_solver = "dmocc"`)
//! against MUMPS: the index finger under the paper's four criteria, the
//! five-finger hand and the muscle-driven finger (their scenarios' criteria
//! and settings), one start from the default guess, for each N. Prints
//! status, iterations, objective and Ipopt's wall time of both and the time
//! ratio (a failed solve prints its error).
//!
//! Run: `cargo run --release --example bench_kkt -- [--n 50 100 ...] [--repeat R]
//! [--hand-max N]` (default N = 50 100 200 400 800, best of R = 1 runs each, the two
//! solvers alternating run by run, the hand
//! at every N up to `--hand-max`, default 800).
use dmocc::ipopt::Settings;
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::solve::{solve_from, OcpSolution, SolveOptions};
use dmocc::ocp::{OptimalControlProblem, PAPER_CRITERIA};
use std::path::Path;

fn args() -> (Vec<usize>, usize, usize) {
    let mut ns = Vec::new();
    let mut repeat = 1;
    let mut hand_max = 800;
    let mut it = std::env::args().skip(1);
    let mut in_n = false;
    while let Some(a) = it.next() {
        match a.as_str() {
            "--n" => in_n = true,
            "--repeat" => {
                in_n = false;
                repeat = it.next().and_then(|r| r.parse().ok()).unwrap_or(1);
            }
            "--hand-max" => {
                in_n = false;
                hand_max = it.next().and_then(|r| r.parse().ok()).unwrap_or(800);
            }
            s if in_n => ns.extend(s.parse::<usize>().ok()),
            _ => {}
        }
    }
    if ns.is_empty() {
        ns = vec![50, 100, 200, 400, 800];
    }
    (ns, repeat.max(1), hand_max)
}

/// The fastest of `repeat` solves with each of `settings` (MUMPS, then dmocc's solver),
/// the solvers alternating (a, b, a, b, ...) so that a slow spell of the machine falls on
/// both.
fn best_of(
    problem: &OptimalControlProblem,
    settings: [&Settings; 2],
    repeat: usize,
) -> [Result<OcpSolution, String>; 2] {
    let guess = default_guess(problem);
    let mut best: [Result<OcpSolution, String>; 2] = [Err("no run".into()), Err("no run".into())];
    for _ in 0..repeat {
        for (s, b) in settings.iter().zip(best.iter_mut()) {
            match solve_from(problem, &guess, s, &mut |_| true) {
                Ok(sol) => {
                    if b.as_ref()
                        .map_or(true, |b| sol.solve_seconds < b.solve_seconds)
                    {
                        *b = Ok(sol);
                    }
                }
                Err(e) => *b = Err(e.to_string()),
            }
        }
    }
    best
}

/// One row of the table: both solves, or the error of the one that failed.
fn row(name: &str, n: usize, problem: &OptimalControlProblem, mumps: &Settings, repeat: usize) {
    let ours = Settings {
        linear_solver: Some("dmocc".into()),
        ..mumps.clone()
    };
    let [a, b] = best_of(problem, [mumps, &ours], repeat);
    let (a, b) = match (a, b) {
        (Ok(a), Ok(b)) => (a, b),
        (a, b) => {
            println!(
                "{name:<20} {n:>5} | MUMPS {:?} | dmocc {:?}",
                a.err(),
                b.err()
            );
            return;
        }
    };
    let rel = (a.objective - b.objective).abs() / a.objective.abs();
    println!(
        "{:<20} {:>5} | {:>26} {:>5} {:>9.3} | {:>26} {:>5} {:>9.3} | {:>6.3} {:>8.1e}",
        name,
        n,
        a.status.to_string(),
        a.iterations,
        a.solve_seconds,
        b.status.to_string(),
        b.iterations,
        b.solve_seconds,
        b.solve_seconds / a.solve_seconds,
        rel
    );
}

fn main() {
    let (ns, repeat, hand_max) = args();
    let mumps = SolveOptions::default().settings;
    let scenarios: Vec<(&str, dmocc::scenario::Scenario)> = [
        ("five_finger_hand", "scenarios/five_finger_hand.toml"),
        ("muscle_finger", "scenarios/index_finger_muscles.toml"),
    ]
    .into_iter()
    .map(|(name, file)| (name, dmocc::scenario::load(Path::new(file)).expect("loads")))
    .collect();
    println!(
        "{:<20} {:>5} | {:>26} {:>5} {:>9} | {:>26} {:>5} {:>9} | {:>6} {:>8}",
        "problem",
        "N",
        "MUMPS status",
        "it",
        "time [s]",
        "dmocc status",
        "it",
        "time [s]",
        "ratio",
        "rel dJ"
    );
    for &n in &ns {
        for c in PAPER_CRITERIA {
            let problem = index_finger_problem(c, n).expect("a criterion");
            row(c, n, &problem, &mumps, repeat);
        }
        for (name, s) in &scenarios {
            if *name == "five_finger_hand" && n > hand_max {
                continue;
            }
            let mut p = s.problem.clone();
            p.intervals = n;
            let settings = Settings {
                linear_solver: None,
                ..s.options.settings.clone()
            };
            row(name, n, &p, &settings, repeat);
        }
    }
}
