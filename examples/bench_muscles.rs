//! The muscle-driven finger's min_excitation (and min_activation) at N = 50, one start
//! from the default guess, beside the torque-driven criteria at the same N: iterations,
//! wall time, time per iteration and the share spent in our callbacks; best of `--repeat`.
//!
//! Run: `cargo run --release --example bench_muscles -- [--repeat 3] [--n 50]`.
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::muscle_driven::finger::index_finger_muscle_problem;
use dmocc::ocp::muscle_driven::{solve_muscle_driven, MuscleQuantity};
use dmocc::ocp::solve::{solve_from, SolveOptions};
use dmocc::ocp::PAPER_CRITERIA;

fn arg(name: &str, default: usize) -> usize {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn row(label: &str, status: &str, iterations: usize, seconds: f64, callbacks: f64, objective: f64) {
    println!(
        "| {label} | {status} | {objective:.9e} | {iterations} | {seconds:.3} | {:.2} | {:.0} % |",
        1e3 * seconds / iterations.max(1) as f64,
        100.0 * callbacks / seconds.max(1e-12)
    );
}

fn main() {
    let repeat = arg("--repeat", 3);
    let n = arg("--n", 50);
    let settings = SolveOptions::default().settings;
    println!("| problem (N = {n}) | status | objective | iterations | solve [s] | ms/iteration | callbacks |");
    println!("|---|---|---|---|---|---|---|");
    for (label, q) in [
        ("muscle-driven min_excitation", MuscleQuantity::Excitation),
        ("muscle-driven min_activation", MuscleQuantity::Activation),
    ] {
        let p = index_finger_muscle_problem(q, n);
        let mut best: Option<dmocc::ocp::muscle_driven::MuscleSolution> = None;
        for _ in 0..repeat {
            let s = solve_muscle_driven(&p, None, &settings, &mut |_| true).expect("solves");
            if best
                .as_ref()
                .is_none_or(|b| s.solution.solve_seconds < b.solution.solve_seconds)
            {
                best = Some(s);
            }
        }
        let s = best.expect("at least one run").solution;
        row(
            label,
            &s.status.to_string(),
            s.iterations,
            s.solve_seconds,
            s.callback_times.total().as_secs_f64(),
            s.objective,
        );
    }
    for name in PAPER_CRITERIA {
        let p = index_finger_problem(name, n).expect("known");
        let guess = default_guess(&p);
        let mut best: Option<dmocc::ocp::solve::OcpSolution> = None;
        for _ in 0..repeat {
            let s = solve_from(&p, &guess, &settings, &mut |_| true).expect("solves");
            if best
                .as_ref()
                .is_none_or(|b| s.solve_seconds < b.solve_seconds)
            {
                best = Some(s);
            }
        }
        let s = best.expect("at least one run");
        row(
            &format!("torque-driven {name}"),
            &s.status.to_string(),
            s.iterations,
            s.solve_seconds,
            s.callback_times.total().as_secs_f64(),
            s.objective,
        );
    }
}
