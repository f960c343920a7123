//! The canonical index finger from Rust: build the problem, solve one criterion with a
//! multi-start, and check the optimum. Run: `cargo run --release --example index_finger`.
use dmocc::ocp::checks::residuals;
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::solve::{solve, SolveOptions};
use dmocc::ocp::Transcription;

fn main() {
    let problem = index_finger_problem("min_torque_change", 50).expect("a known criterion");
    let options = SolveOptions {
        starts: 4,
        ..SolveOptions::default()
    };
    let solution = solve(&problem, None, &options, &mut |_start, _iteration| true)
        .expect("a well-formed problem");
    let nlp = Transcription::new(problem, &solution.trajectory).expect("same problem");
    let checks = residuals(&nlp, &solution.trajectory);
    println!(
        "{}: {} with J = {:.10e} after {} iterations ({}/{} starts reached it)",
        solution.criterion,
        solution.status,
        solution.objective,
        solution.iterations,
        solution.starts.reached_best,
        solution.starts.tried
    );
    println!(
        "max DEL residual {:.1e}, fingertip error {:.1e} m",
        checks.del_max, checks.target
    );
    let end = solution.trajectory.u.last().expect("N + 1 nodes");
    let deg: Vec<f64> = end.iter().map(|u| u.to_degrees()).collect();
    println!("final joint angles (MCP, PIP, DIP) = {deg:.2?} deg");
}
