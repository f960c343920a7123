//! Quick solve of the four criteria (development aid).
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::solve::{solve, SolveOptions};
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(50);
    for name in [
        "min_effort",
        "min_torque_change",
        "min_kinetic_energy",
        "min_jerk",
        "min_angular_jerk",
    ] {
        let p = index_finger_problem(name, n).unwrap();
        let opts = SolveOptions::default();
        let s = solve(&p, None, &opts, &mut |_, _| true).unwrap();
        println!(
            "{name}: {} obj {:.10e} iters {} time {:.3}s",
            s.status, s.objective, s.iterations, s.solve_seconds
        );
    }
}
