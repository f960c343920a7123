//! Solve time with dmocc's own KKT solver (`linear_solver = "dmocc"`)
//! against MUMPS: the index finger under the paper's four criteria and the
//! five-finger hand, one start from the default guess, for each N. Prints
//! status, iterations, objective and wall time of both and the time ratio.
//!
//! Run: `cargo run --release --example bench_kkt -- [--n 50 100 ...] [--repeat R]
//! [--hand-max N]` (default N = 50 100 200 400 800, best of R = 1 runs each, the hand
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

fn best_of(problem: &OptimalControlProblem, settings: &Settings, repeat: usize) -> OcpSolution {
    let guess = default_guess(problem);
    let mut best: Option<OcpSolution> = None;
    for _ in 0..repeat {
        let sol = solve_from(problem, &guess, settings, &mut |_| true).expect("solves");
        if best
            .as_ref()
            .is_none_or(|b| sol.solve_seconds < b.solve_seconds)
        {
            best = Some(sol);
        }
    }
    best.expect("at least one run")
}

fn main() {
    let (ns, repeat, hand_max) = args();
    let mumps = SolveOptions::default().settings;
    let ours = Settings {
        linear_solver: Some("dmocc".into()),
        ..mumps.clone()
    };
    let hand = dmocc::scenario::load(Path::new("scenarios/five_finger_hand.toml")).expect("loads");
    println!(
        "{:<20} {:>5} | {:>22} {:>5} {:>9} | {:>22} {:>5} {:>9} | {:>6} {:>8}",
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
        let mut cases: Vec<(String, OptimalControlProblem)> = PAPER_CRITERIA
            .iter()
            .map(|c| {
                (
                    c.to_string(),
                    index_finger_problem(c, n).expect("a criterion"),
                )
            })
            .collect();
        if n <= hand_max {
            let mut p = hand.problem.clone();
            p.intervals = n;
            cases.push(("five_finger_hand".into(), p));
        }
        for (name, problem) in &cases {
            let a = best_of(problem, &mumps, repeat);
            let b = best_of(problem, &ours, repeat);
            let rel = (a.objective - b.objective).abs() / a.objective.abs();
            println!(
                "{:<20} {:>5} | {:>22} {:>5} {:>9.3} | {:>22} {:>5} {:>9.3} | {:>6.3} {:>8.1e}",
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
    }
}
