//! A double pendulum swung up from hanging to upright with the least effort, defined in
//! Rust (the same problem as scenarios/double_pendulum.toml).
//! Run: `cargo run --release --example double_pendulum`.
use dmocc::mechanics::builder::{SystemBuilder, BASE};
use dmocc::mechanics::{Matter, Shape};
use dmocc::ocp::builder::ProblemBuilder;
use dmocc::ocp::solve::{solve, SolveOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let rod = Shape::Cylinder {
        length: 0.5,
        radius: 0.02,
    };
    let mut system = SystemBuilder::new([0.0, 0.0, -9.81]);
    let upper = system.body("upper", rod.clone(), Matter::Mass(1.0))?;
    let lower = system.body("lower", rod, Matter::Mass(1.0))?;
    system.revolute("shoulder", BASE, upper, [1.0, 0.0, 0.0]);
    system.revolute("elbow", upper, lower, [1.0, 0.0, 0.0]);

    let problem = ProblemBuilder::new(system.build()?, 2.0, 120)
        .initial_deg(&[-90.0, 0.0]) // hanging: R_x(-90 deg) turns e_y to -e_z
        .final_configuration_deg(&[90.0, 0.0]) // upright
        .joint_bounds_deg(&[(-170.0, 170.0), (-170.0, 170.0)]) // an arm: no whirling round
        .torque_bounds(&[(-20.0, 20.0), (-10.0, 10.0)])
        .criterion("min_effort")
        .build()?;

    let options = SolveOptions {
        starts: 4,
        ..SolveOptions::default()
    };
    let solution = solve(&problem, None, &options, &mut |_, _| true)?;
    println!(
        "{}: {} effort {:.6} N^2 m^2 s after {} iterations ({} of {} starts reached it)",
        solution.criterion,
        solution.status,
        solution.objective,
        solution.iterations,
        solution.starts.reached_best,
        solution.starts.tried
    );
    let peak = solution
        .trajectory
        .tau
        .iter()
        .flatten()
        .fold(0.0f64, |m, t| m.max(t.abs()));
    println!("largest joint torque {peak:.3} N m");
    Ok(())
}
