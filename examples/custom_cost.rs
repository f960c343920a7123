//! A user-defined criterion by automatic differentiation (`ocp::custom`): the hand of a
//! planar two-link arm (the arm of scenarios/two_link_arm.toml) follows a half circle
//! (a tracking cost dt sum_n |x(u_n) - c(t_n)|^2 written once over a generic num-dual
//! scalar) with a little effort (min_effort) and passes through a via-point 4 cm off the
//! circle at t = T/2 (a custom equality constraint at one node). No derivative is written
//! by hand.
//! Run: `cargo run --release --example custom_cost`.
use dmocc::mechanics::builder::{SystemBuilder, BASE};
use dmocc::mechanics::{BodyPoint, Matter, Shape};
use dmocc::nalgebra::Vector3;
use dmocc::ocp::builder::ProblemBuilder;
use dmocc::ocp::custom::{
    CustomConstraint, CustomCost, NodeConstraint, NodeCost, NodeValues, Real,
};
use dmocc::ocp::solve::SolveOptions;
use std::f64::consts::PI;

const UPPER: f64 = 0.30;
const FORE: f64 = 0.33;
const DURATION: f64 = 1.0;
const CENTRE: [f64; 2] = [0.0, 0.38];
const RADIUS: f64 = 0.12;

/// The reference c(t) in the (y, z) plane: the half circle from angle 0 to pi about
/// CENTRE, with the rest-to-rest time law s = 10 r^3 - 15 r^4 + 6 r^5, r = t / T.
fn reference(t: f64) -> [f64; 2] {
    let r = (t / DURATION).clamp(0.0, 1.0);
    let phi = PI * r * r * r * (10.0 - 15.0 * r + 6.0 * r * r);
    [
        CENTRE[0] + RADIUS * phi.cos(),
        CENTRE[1] + RADIUS * phi.sin(),
    ]
}

/// f = |x(u_n) - c(t_n)|^2 of the hand x.
#[derive(Debug)]
struct Tracking {
    hand: BodyPoint,
}

impl NodeCost for Tracking {
    fn name(&self) -> String {
        "tracking".into()
    }
    fn eval<D: Real>(&self, v: &NodeValues<'_, D>) -> D {
        let x = v.point(&self.hand);
        let c = reference(v.time);
        (x[1] - c[0]).powi(2) + (x[2] - c[1]).powi(2)
    }
}

/// g = (y, z) of the hand.
#[derive(Debug)]
struct Hand {
    hand: BodyPoint,
}

impl NodeConstraint for Hand {
    fn name(&self) -> String {
        "hand".into()
    }
    fn rows(&self) -> usize {
        2
    }
    fn eval<D: Real>(&self, v: &NodeValues<'_, D>, out: &mut [D]) {
        let x = v.point(&self.hand);
        out[0] = x[1];
        out[1] = x[2];
    }
}

/// Joint angles [deg] that put the hand at (y, z), elbow bent positively.
fn inverse_kinematics(p: [f64; 2]) -> [f64; 2] {
    let r2 = p[0] * p[0] + p[1] * p[1];
    let elbow = ((r2 - UPPER * UPPER - FORE * FORE) / (2.0 * UPPER * FORE)).acos();
    let shoulder = p[1].atan2(p[0]) - (FORE * elbow.sin()).atan2(UPPER + FORE * elbow.cos());
    [shoulder.to_degrees(), elbow.to_degrees()]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut system = SystemBuilder::new([0.0, 0.0, 0.0]); // a horizontal plane
    let upper = system.body(
        "upper_arm",
        Shape::Cylinder {
            length: UPPER,
            radius: 0.04,
        },
        Matter::Mass(1.59),
    )?;
    let fore = system.body(
        "forearm",
        Shape::Cylinder {
            length: FORE,
            radius: 0.035,
        },
        Matter::Mass(1.44),
    )?;
    system.revolute("shoulder", BASE, upper, [1.0, 0.0, 0.0]);
    system.revolute("elbow", upper, fore, [1.0, 0.0, 0.0]);
    let system = system.build()?;
    let hand = BodyPoint::new(&system, 1, &Vector3::new(0.0, FORE, 0.0));

    let half = DURATION / 2.0;
    let on_circle = reference(half);
    let via = [on_circle[0], on_circle[1] + 0.04]; // 4 cm outside the circle at its top
    let end = reference(DURATION);
    let problem = ProblemBuilder::new(system, DURATION, 50)
        .initial_deg(&inverse_kinematics(reference(0.0)))
        .final_point(fore, [0.0, FORE, 0.0], [0.0, end[0], end[1]])
        .joint_bounds_deg(&[(-90.0, 180.0), (0.0, 160.0)])
        .criterion("min_effort")
        .custom_cost(1e4, CustomCost::sum(Tracking { hand: hand.clone() }))
        .custom_constraint(CustomConstraint::equal_at_time(
            Hand { hand: hand.clone() },
            half,
            via.to_vec(),
        ))
        .build()?;

    let solution = problem.solve(&SolveOptions::default())?;
    let it = &solution.trajectory;
    let node = (half / it.dt).round() as usize;
    let x = hand.position(it.nodes[node].q.as_slice());
    let via_error = ((x[1] - via[0]).powi(2) + (x[2] - via[1]).powi(2)).sqrt();
    let (mut worst, mut sum) = (0.0f64, 0.0);
    for (n, node) in it.nodes.iter().enumerate() {
        let x = hand.position(node.q.as_slice());
        let c = reference(n as f64 * it.dt);
        let e = ((x[1] - c[0]).powi(2) + (x[2] - c[1]).powi(2)).sqrt();
        worst = worst.max(e);
        sum += e * e;
    }
    println!(
        "{}: {} objective {:.8e} after {} iterations ({:.3} s)",
        solution.criterion,
        solution.status,
        solution.objective,
        solution.iterations,
        solution.solve_seconds
    );
    println!(
        "via-point error {via_error:.2e} m at t = {half} s; tracking error rms {:.4} m, largest {:.4} m",
        (sum / it.nodes.len() as f64).sqrt(),
        worst
    );
    let effort = it.dt * it.tau.iter().flatten().map(|t| t * t).sum::<f64>();
    println!(
        "effort {effort:.6e} N^2 m^2 s, tracking {:.6e} m^2 s (weighted 1e4)",
        (solution.objective - effort) / 1e4
    );
    println!(
        "{}",
        dmocc::report::quality_summary::quality_line(&solution.quality)
    );
    Ok(())
}
