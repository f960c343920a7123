//! How the muscle-driven min_excitation motion depends on the uncertain maximum isometric
//! forces: every F_max scaled by the same factor, one solve per factor (default guess),
//! with the fingertip's distance to its logarithmic spiral, the joint coordination and the
//! peak excitations.
//!
//! Run: `cargo run --release --example muscle_force_sweep -- [--scales 0.33,0.5,1,2,3]`.
use dmocc::ocp::muscle_driven::finger::index_finger_muscle_problem;
use dmocc::ocp::muscle_driven::{solve_muscle_driven, MuscleQuantity};
use dmocc::ocp::solve::SolveOptions;
use dmocc::report::spiral_metrics;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scales: Vec<f64> = args
        .iter()
        .position(|a| a == "--scales")
        .and_then(|i| args.get(i + 1))
        .map(|v| v.split(',').filter_map(|s| s.parse().ok()).collect())
        .unwrap_or_else(|| vec![1.0 / 3.0, 0.5, 1.0, 2.0, 3.0]);
    let settings = SolveOptions::default().settings;
    println!("| F_max scale | status | J | iterations | radial difference to spiral [m] | slope difference [m/rad] | node where DIP passes 35 deg | node where PIP passes 35 deg | max MCP [deg] | peak excitation (muscle) |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for scale in scales {
        let mut p = index_finger_muscle_problem(MuscleQuantity::Excitation, 50);
        for m in &mut p.muscles.muscles {
            m.max_isometric_force *= scale;
        }
        let sol = solve_muscle_driven(&p, None, &settings, &mut |_| true).expect("solves");
        let it = &sol.solution.trajectory;
        let point = p.base.target.first_point().expect("a tip").clone();
        let tip: Vec<Vec<f64>> = it
            .nodes
            .iter()
            .map(|n| point.position(n.q.as_slice()).as_slice().to_vec())
            .collect();
        let spiral = spiral_metrics(&tip).expect("a path");
        let passes = |j: usize| {
            it.u.iter()
                .position(|u| u[j].to_degrees() > 35.0)
                .map_or("-".to_string(), |k| k.to_string())
        };
        let mcp =
            it.u.iter()
                .map(|u| u[0].to_degrees())
                .fold(f64::MIN, f64::max);
        let (mut peak, mut who) = (0.0, 0);
        for en in &sol.state.e {
            for (m, e) in en.iter().enumerate() {
                if *e > peak {
                    peak = *e;
                    who = m;
                }
            }
        }
        println!(
            "| {scale:.3} | {} | {:.6e} | {} | {:.4} | {:.4} | {} | {} | {mcp:.1} | {peak:.3} ({}) |",
            sol.solution.status,
            sol.solution.objective,
            sol.solution.iterations,
            spiral.mean_radial_difference,
            spiral.mean_slope_difference,
            passes(2),
            passes(1),
            p.muscles.muscles[who].name
        );
    }
}
