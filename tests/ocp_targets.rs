//! Targets and constraints that used to be quietly wrong:
//! - orientation targets from 0 to 180 deg, in both transcriptions (the three rows
//!   vee(R_t^T R - R^T R_t) = 0 alone also vanish 180 deg from the target; the trace row
//!   tr(R_t^T R) >= 1 excludes that root);
//! - a point target straight above a hanging chain (a singular start for inverse
//!   kinematics), through a scenario file and on a spherical shoulder through the library;
//! - path constraints at node 0.
use dmocc::ipopt::{Problem, Solver, Status};
use dmocc::mechanics::builder::{SystemBuilder, BASE};
use dmocc::mechanics::kinematics::{axis_rotation, geometry_rotation};
use dmocc::mechanics::{BodyPoint, JointKind, Matter, MultibodySystem, Shape};
use dmocc::ocp::builder::ProblemBuilder;
use dmocc::ocp::initial_guess::{default_guess, inverse_kinematics, rotation_log_any};
use dmocc::ocp::problem::ProblemError;
use dmocc::ocp::redundant::RedundantTranscription;
use dmocc::ocp::solve::{solve_from, solve_from_with, SolveOptions, TranscriptionKind};
use dmocc::ocp::{OptimalControlProblem, PathConstraint, Target};
use nalgebra::{DVector, Matrix3, Vector3};

fn free_box() -> MultibodySystem {
    let mut b = SystemBuilder::new([0.0, 0.0, 0.0]);
    let body = b
        .body(
            "box",
            Shape::Box {
                size: [0.3, 0.2, 0.1],
            },
            Matter::Mass(1.0),
        )
        .unwrap();
    let j = b.joint("free", JointKind::Free, BASE, body);
    b.joint_points(j, [0.0, 0.0, 0.0], [0.0, 0.1, 0.0]);
    b.build().unwrap()
}

fn reorientation(deg: f64, n: usize) -> (OptimalControlProblem, Matrix3<f64>) {
    let mut p = ProblemBuilder::new(free_box(), 2.0, n)
        .torque_bounds(&[
            (0.0, 0.0),
            (0.0, 0.0),
            (0.0, 0.0),
            (-0.5, 0.5),
            (-0.5, 0.5),
            (-0.5, 0.5),
        ])
        .criterion("min_effort")
        .build()
        .unwrap();
    let axis = Vector3::new(0.2, 0.3, 1.0).normalize();
    let target = axis_rotation::<f64>(&axis, deg.to_radians());
    p.target = Target::Orientation {
        body: 0,
        rotation: target,
    };
    (p, target)
}

/// The largest relative defect of the discrete angular momentum balance
/// L_{n+1/2} - L_{n-1/2} = R(q_n) dt/2 (tau_{n-1} + tau_n) (body torques turned to the world).
fn momentum_defect(p: &OptimalControlProblem, q: &[Vec<f64>], tau: &[Vec<f64>]) -> (f64, f64) {
    let ld = dmocc::mechanics::MidpointLagrangian::new(&p.system, p.dt());
    let dt = p.dt();
    let l = |k: usize| {
        ld.angular_momentum(
            &DVector::from_column_slice(&q[k]),
            &DVector::from_column_slice(&q[k + 1]),
            &Vector3::zeros(),
        )
    };
    let n = p.intervals;
    let scale = (0..n).map(|k| l(k).norm()).fold(0.0f64, f64::max);
    let mut worst = 0.0f64;
    for k in 1..n {
        let axes = Matrix3::from_columns(&[
            Vector3::from_column_slice(&q[k][3..6]),
            Vector3::from_column_slice(&q[k][6..9]),
            Vector3::from_column_slice(&q[k][9..12]),
        ]);
        let impulse = axes
            * (Vector3::from_column_slice(&tau[k - 1][3..6])
                + Vector3::from_column_slice(&tau[k][3..6]))
            * (dt / 2.0);
        worst = worst.max((l(k) - l(k - 1) - impulse).norm() / scale.max(1e-300));
    }
    (scale, worst)
}

#[test]
fn the_rotation_log_handles_half_turns() {
    for deg in [0.0, 30.0, 90.0, 179.0, 179.9999, 180.0] {
        for axis in [
            Vector3::z(),
            Vector3::new(0.2, 0.3, 1.0).normalize(),
            Vector3::new(-1.0, 0.5, 0.1).normalize(),
        ] {
            let r = axis_rotation::<f64>(&axis, f64::to_radians(deg));
            let theta = rotation_log_any(&r);
            let back = axis_rotation::<f64>(&theta, 1.0);
            let back = if theta.norm() > 0.0 {
                axis_rotation::<f64>(&theta.normalize(), theta.norm())
            } else {
                back
            };
            assert!(
                (back - r).abs().max() < 1e-9,
                "{deg} deg about {axis:?}: {theta:?}"
            );
        }
    }
}

#[test]
fn orientation_targets_from_0_to_180_deg_are_reached_in_both_transcriptions() {
    let n = 20;
    let settings = SolveOptions::default().settings;
    for deg in [0.0, 45.0, 90.0, 135.0, 160.0, 170.0, 180.0] {
        let (p, target) = reorientation(deg, n);
        let guess = default_guess(&p);
        // Redundant: directors and body torques, with the angular momentum balance.
        let mut nlp = RedundantTranscription::new(p.clone(), &guess).unwrap();
        let sol = Solver::new(settings.clone()).solve(&mut nlp).unwrap();
        assert_eq!(sol.status, Status::Succeeded, "{deg} deg, redundant");
        let nq = 12;
        let q: Vec<Vec<f64>> = std::iter::once(p.system.configuration_of(&[0.0; 6]))
            .chain((0..n).map(|k| sol.x[k * nq..(k + 1) * nq].to_vec()))
            .collect();
        let tau: Vec<Vec<f64>> = (0..n)
            .map(|k| sol.x[n * nq + 6 * k..n * nq + 6 * k + 6].to_vec())
            .collect();
        let err = (geometry_rotation(&p.system, &q[n], 0) - target)
            .abs()
            .max();
        let (lmax, defect) = momentum_defect(&p, &q, &tau);
        println!(
            "{deg:5.1} deg redundant: {} in {:3} iterations, J = {:.6e}, orientation error {err:.1e}, max |L| {lmax:.3e}, balance defect {defect:.1e}",
            sol.status,
            sol.iterations,
            nlp.criterion_value(&sol.x)
        );
        assert!(err < 1e-8, "{deg} deg: orientation error {err:e}");
        if deg > 0.0 {
            assert!(lmax > 1e-3, "{deg} deg: the box must turn");
            assert!(defect < 1e-11, "{deg} deg: {defect:e}");
        }
        // Reduced: rotation-vector coordinates of the free joint.
        let red = solve_from_with(
            &p,
            &guess,
            &settings,
            TranscriptionKind::Reduced,
            &mut |_| true,
        )
        .unwrap();
        let q_end = p.system.configuration_of(red.trajectory.u.last().unwrap());
        let err_r = (geometry_rotation(&p.system, &q_end, 0) - target)
            .abs()
            .max();
        println!(
            "{deg:5.1} deg reduced:   {} in {:3} iterations, J = {:.6e}, orientation error {err_r:.1e}",
            red.status, red.iterations, red.objective
        );
        assert_eq!(red.status, Status::Succeeded, "{deg} deg, reduced");
        assert!(err_r < 1e-8, "{deg} deg reduced: {err_r:e}");
        // (The objectives differ: the reduced controls are generalised forces of the
        // rotation vector, not body torques.)
    }
}

/// The double pendulum of scenarios/double_pendulum.toml with the lower rod's end
/// at (0, 0, 0.95) m: straight above the hanging start, inside the 1.0 m reach.
const REACH_UP: &str = "scenarios/double_pendulum_reach_up.toml";

#[test]
fn a_target_straight_above_a_hanging_chain_is_reachable() {
    let s = dmocc::scenario::load(std::path::Path::new(REACH_UP)).unwrap();
    let p = &s.problem;
    let (posture, dist) = inverse_kinematics(p, &p.initial.u);
    println!(
        "posture {:?} deg, distance {dist:.2e} m",
        posture.iter().map(|v| v.to_degrees()).collect::<Vec<_>>()
    );
    assert!(dist < 1e-12);
    // The hanging start itself is singular: J^T (x - x*) = 0 there.
    let (point, position) = p.target.points()[0];
    let node = dmocc::mechanics::NodalKinematics::new(&p.system, &p.initial.u);
    let r = point.position(node.q.as_slice()) - position;
    assert!((point.jacobian(&node).transpose() * r).amax() < 1e-12);
    let guess = default_guess(p);
    let end = guess.nodes.last().unwrap();
    assert!((point.position(end.q.as_slice()) - position).norm() < 1e-12);
}

fn spherical_shoulder() -> (OptimalControlProblem, BodyPoint, Vector3<f64>) {
    let mut b = SystemBuilder::new([0.0, 0.0, -9.81]);
    let rod = |b: &mut SystemBuilder, name: &str| {
        b.body(
            name,
            Shape::Cylinder {
                length: 0.5,
                radius: 0.02,
            },
            Matter::Mass(1.0),
        )
        .unwrap()
    };
    let upper = rod(&mut b, "upper");
    let lower = rod(&mut b, "lower");
    b.joint("shoulder", JointKind::Spherical, BASE, upper);
    b.joint(
        "elbow",
        JointKind::Revolute { axis: Vector3::x() },
        upper,
        lower,
    );
    let system = b.build().unwrap();
    // Hanging: the rods lie along their geometry y axis; turn it to -z about x.
    let tip = BodyPoint::new(&system, 1, &Vector3::new(0.0, 0.5, 0.0));
    let position = Vector3::new(0.0, 0.0, 0.95);
    let mut p = ProblemBuilder::new(system, 2.0, 40)
        .initial_deg(&[-90.0, 0.0, 0.0, 0.0])
        .criterion("min_effort")
        .build()
        .unwrap();
    p.target = Target::Point {
        point: tip.clone(),
        position,
    };
    (p, tip, position)
}

/// The library path of the same problem on a spherical shoulder: the default guess used to
/// stay frozen at the hanging start (inverse kinematics stuck at the singular posture), and
/// Ipopt then ended in Infeasible_Problem_Detected. Now the guess ends at the target.
#[test]
fn a_spherical_shoulder_guess_reaches_a_target_straight_above() {
    let (p, tip, position) = spherical_shoulder();
    let x0 = tip.position(&p.system.configuration_of(&p.initial.u));
    assert!((x0 - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-12);
    let node = dmocc::mechanics::NodalKinematics::new(&p.system, &p.initial.u);
    assert!((tip.jacobian(&node).transpose() * (x0 - position)).amax() < 1e-12);
    let guess = default_guess(&p);
    let end = tip.position(guess.nodes.last().unwrap().q.as_slice());
    println!("guess ends at {end:?}");
    assert!((end - position).norm() < 1e-12);
    let nlp = dmocc::ocp::Transcription::new(p.clone(), &guess).unwrap();
    let r = dmocc::ocp::checks::residuals(&nlp, &guess);
    assert!(r.target < 1e-12, "{r:?}");
}

fn tip_above(lower: f64) -> PathConstraint {
    PathConstraint {
        point: dmocc::ocp::index_finger::finger_tip_point(),
        direction: Vector3::z(),
        lower,
        upper: f64::INFINITY,
    }
}

#[test]
fn a_fixed_initial_posture_outside_a_path_constraint_is_refused() {
    let mut p = dmocc::ocp::index_finger::index_finger_problem("min_effort", 10).unwrap();
    // The outstretched finger's tip is at z = 0; require z >= 0.001 m.
    p.path_constraints.push(tip_above(0.001));
    match p.validate() {
        Err(ProblemError::Invalid(m)) => {
            println!("{m}");
            assert!(m.contains("path constraint 0") && m.contains("initial posture"));
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    // At its boundary (z >= 0) it holds.
    p.path_constraints[0] = tip_above(0.0);
    p.validate().unwrap();
    // The same through a scenario file: the error names the file and the entry.
    let text = std::fs::read_to_string("scenarios/index_finger.toml").unwrap()
        + "\n[[path_constraints]]\nbody = \"distal\"\nnormal = [0.0, 0.0, 1.0]\noffset = 0.001\n";
    let e = dmocc::scenario::parse(&text, "finger_above.toml")
        .unwrap_err()
        .to_string();
    println!("{e}");
    assert!(
        e.contains("finger_above.toml") && e.contains("path_constraints[0]"),
        "{e}"
    );
    assert!(e.contains("initial posture"), "{e}");
}

#[test]
fn a_free_initial_posture_keeps_the_path_constraint_at_node_0() {
    let mut p = dmocc::ocp::index_finger::index_finger_problem("min_effort", 20).unwrap();
    p.initial.free = true;
    p.initial.u = vec![0.0, 0.3, 0.3];
    p.path_constraints.push(tip_above(0.001));
    let guess = default_guess(&p);
    let sol = solve_from(&p, &guess, &SolveOptions::default().settings, &mut |_| true).unwrap();
    assert_eq!(sol.status, Status::Succeeded);
    let tip = dmocc::ocp::index_finger::finger_tip_point();
    let z: Vec<f64> = sol
        .trajectory
        .nodes
        .iter()
        .map(|n| tip.position(n.q.as_slice()).z)
        .collect();
    println!(
        "tip z at n = 0: {:.3e} m, min over n {:.3e} m",
        z[0],
        z.iter().cloned().fold(f64::INFINITY, f64::min)
    );
    assert!(z.iter().all(|&v| v >= 0.001 - 1e-9));
    let nlp = dmocc::ocp::Transcription::new(p.clone(), &sol.trajectory).unwrap();
    assert!(nlp.num_constraints() > 0);
}
