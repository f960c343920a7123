//! Solve time with dmocc's own KKT solver (`linear_solver = "dmocc"`)
//! against MUMPS: the index finger under the paper's four criteria, the
//! five-finger hand (its scenario's criterion and settings) and the muscle-driven
//! finger under min_excitation and min_activation (its canonical problem,
//! `index_finger_muscle_problem`), one start from the default guess, for each N. Prints
//! status, iterations, objective and Ipopt's wall time of both and the time
//! ratio (a failed solve prints its error).
//!
//! Run: `cargo run --release --example bench_kkt -- [--n 50 100 ...] [--repeat R]
//! [--hand-max N] [--muscle-max N]` (default N = 50 100 200 400 800, best of R = 1 runs
//! each, the two solvers alternating run by run, the hand and the muscle-driven finger
//! at every N up to `--hand-max` and `--muscle-max`, default 800).
use dmocc::ipopt::Settings;
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::muscle_driven::finger::index_finger_muscle_problem;
use dmocc::ocp::muscle_driven::{solve_muscle_driven, MuscleDrivenProblem, MuscleQuantity};
use dmocc::ocp::solve::{solve_from, OcpSolution, SolveOptions};
use dmocc::ocp::{OptimalControlProblem, PAPER_CRITERIA};
use std::path::Path;

/// The benchmark's command line: N values, repeats, and the largest N of the hand and of
/// the muscle-driven finger.
struct Args {
    ns: Vec<usize>,
    repeat: usize,
    hand_max: usize,
    muscle_max: usize,
}

fn args() -> Args {
    let mut ns = Vec::new();
    let mut repeat = 1;
    let mut hand_max = 800;
    let mut muscle_max = 800;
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
            "--muscle-max" => {
                in_n = false;
                muscle_max = it.next().and_then(|r| r.parse().ok()).unwrap_or(800);
            }
            s if in_n => ns.extend(s.parse::<usize>().ok()),
            _ => {}
        }
    }
    if ns.is_empty() {
        ns = vec![50, 100, 200, 400, 800];
    }
    Args {
        ns,
        repeat: repeat.max(1),
        hand_max,
        muscle_max,
    }
}

/// The fastest of `repeat` solves with each of `settings` (MUMPS, then dmocc's solver),
/// the solvers alternating (a, b, a, b, ...) so that a slow spell of the machine falls on
/// both.
fn best_of(
    solve: &dyn Fn(&Settings) -> Result<OcpSolution, String>,
    settings: [&Settings; 2],
    repeat: usize,
) -> [Result<OcpSolution, String>; 2] {
    let mut best: [Result<OcpSolution, String>; 2] = [Err("no run".into()), Err("no run".into())];
    for _ in 0..repeat {
        for (s, b) in settings.iter().zip(best.iter_mut()) {
            match solve(s) {
                Ok(sol) => {
                    if b.as_ref()
                        .map_or(true, |b| sol.solve_seconds < b.solve_seconds)
                    {
                        *b = Ok(sol);
                    }
                }
                Err(e) => *b = Err(e),
            }
        }
    }
    best
}

/// One row of the table: both solves of `solve`, or the error of the one that failed.
fn row(
    name: &str,
    n: usize,
    solve: &dyn Fn(&Settings) -> Result<OcpSolution, String>,
    mumps: &Settings,
    repeat: usize,
) {
    let ours = Settings {
        linear_solver: Some("dmocc".into()),
        ..mumps.clone()
    };
    let [a, b] = best_of(solve, [mumps, &ours], repeat);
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

/// A torque-driven problem from its default guess.
fn torque_driven(
    problem: &OptimalControlProblem,
) -> impl Fn(&Settings) -> Result<OcpSolution, String> + '_ {
    let guess = default_guess(problem);
    move |s| solve_from(problem, &guess, s, &mut |_| true).map_err(|e| e.to_string())
}

/// A muscle-driven problem from its default start.
fn muscle_driven(
    problem: &MuscleDrivenProblem,
) -> impl Fn(&Settings) -> Result<OcpSolution, String> + '_ {
    move |s| {
        solve_muscle_driven(problem, None, s, &mut |_| true)
            .map(|m| m.solution)
            .map_err(|e| e.to_string())
    }
}

fn main() {
    let Args {
        ns,
        repeat,
        hand_max,
        muscle_max,
    } = args();
    let mumps = SolveOptions::default().settings;
    let hand = dmocc::scenario::load(Path::new("scenarios/five_finger_hand.toml")).expect("loads");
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
            row(c, n, &torque_driven(&problem), &mumps, repeat);
        }
        if n <= hand_max {
            let mut p = hand.problem.clone();
            p.intervals = n;
            let settings = Settings {
                linear_solver: None,
                ..hand.options.settings.clone()
            };
            row("five_finger_hand", n, &torque_driven(&p), &settings, repeat);
        }
        for (name, q) in [
            ("min_excitation", MuscleQuantity::Excitation),
            ("min_activation", MuscleQuantity::Activation),
        ] {
            if n > muscle_max {
                continue;
            }
            let p = index_finger_muscle_problem(q, n);
            row(name, n, &muscle_driven(&p), &mumps, repeat);
        }
    }
}
