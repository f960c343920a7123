//! Every scenario file in `scenarios/` loads, solves to Solve_Succeeded and meets its
//! constraints, and each shows the physics it is there for.
use dmocc::ipopt::Status;
use dmocc::ocp::checks::{residuals_in, Residuals};
use dmocc::ocp::solve::{solve, OcpSolution};
use dmocc::ocp::{Target, Transcription};
use dmocc::scenario::{self, Scenario};
use std::path::Path;

fn solved(file: &str) -> (Scenario, OcpSolution, Residuals) {
    let s = scenario::load(Path::new(file)).unwrap();
    let sol = solve(&s.problem, None, &s.options, &mut |_, _| true).unwrap();
    let r = residuals_in(&s.problem, s.options.transcription, &sol.trajectory).unwrap();
    println!(
        "{file}: {} J = {:.8e}, {} iterations, {:.3} s, starts {}/{}; {r:?}",
        sol.status,
        sol.objective,
        sol.iterations,
        sol.solve_seconds,
        sol.starts.reached_best,
        sol.starts.tried
    );
    assert_eq!(sol.status, Status::Succeeded, "{file}");
    assert!(
        r.del_max <= 1e-9 && r.initial_momentum <= 1e-9 && r.final_momentum <= 1e-9,
        "{file}: {r:?}"
    );
    assert!(
        r.target <= 1e-8 && r.bound_violation == 0.0 && r.holonomic <= 1e-13,
        "{file}: {r:?}"
    );
    (s, sol, r)
}

fn tip_path(s: &Scenario, sol: &OcpSolution) -> Vec<nalgebra::Vector3<f64>> {
    let Target::Point { point, .. } = &s.problem.target else {
        panic!("a point target")
    };
    sol.trajectory
        .nodes
        .iter()
        .map(|n| point.position(n.q.as_slice()))
        .collect()
}

#[test]
fn every_scenario_file_is_solved_by_a_test() {
    let mut files: Vec<String> = std::fs::read_dir("scenarios")
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    files.sort();
    assert_eq!(
        files,
        [
            "double_pendulum.toml",
            "double_pendulum_reach_up.toml",
            "five_finger_hand.toml",
            "free_body_reorientation.toml",
            "index_finger.toml",
            // Solved (min_excitation, min_activation at N = 50 and 100) by tests/muscle_ocp.rs.
            "index_finger_muscles.toml",
            "index_finger_universal.toml",
            "two_link_arm.toml"
        ],
        "a new scenario file needs its test here"
    );
    solved("scenarios/index_finger.toml");
}

/// Uno, Kawato and Suzuki (1989): under minimum torque change a planar reach is nearly
/// straight with a single-peaked hand speed.
#[test]
fn two_link_arm_reaches_along_a_nearly_straight_path() {
    let (s, sol, _) = solved("scenarios/two_link_arm.toml");
    let tip = tip_path(&s, &sol);
    let (a, b) = (tip[0], *tip.last().unwrap());
    let chord = (b - a).norm();
    let dev = tip
        .iter()
        .map(|p| (p - a).cross(&(b - a)).norm() / chord)
        .fold(0.0f64, f64::max);
    let speeds: Vec<f64> = tip.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
    let peak = speeds
        .iter()
        .enumerate()
        .fold((0, 0.0), |m, (i, &v)| if v > m.1 { (i, v) } else { m })
        .0;
    println!(
        "chord {chord:.4} m, largest deviation {dev:.4} m ({:.1} %), speed peak at {:.2} T",
        100.0 * dev / chord,
        peak as f64 / speeds.len() as f64
    );
    assert!(chord > 0.25);
    assert!(
        dev / chord < 0.06,
        "the hand path bends by {:.1} % of its length",
        100.0 * dev / chord
    );
    assert!(
        (peak as f64 / speeds.len() as f64 - 0.5).abs() < 0.17,
        "speed peak at {peak}"
    );
    // One peak: the speed rises to it and falls after it.
    assert!(speeds[..peak].windows(2).all(|w| w[1] >= w[0] * 0.999));
    assert!(speeds[peak..].windows(2).all(|w| w[1] <= w[0] * 1.001));
}

/// A universal MCP joint lets the fingertip leave the finger's plane: the x component of
/// the target is now a real constraint row, and the abduction angle does the work.
#[test]
fn universal_mcp_finger_reaches_out_of_its_plane() {
    let (s, sol, _) = solved("scenarios/index_finger_universal.toml");
    assert_eq!(s.dof_names, ["mcp_flexion", "mcp_abduction", "pip", "dip"]);
    let nlp = Transcription::new(s.problem.clone(), &sol.trajectory).unwrap();
    assert_eq!(nlp.target_components(), [0, 1, 2]);
    let tip = tip_path(&s, &sol);
    assert!((tip.last().unwrap().x - 0.015).abs() < 1e-8);
    let abduction = sol.trajectory.u.last().unwrap()[1];
    println!("final abduction {:.2} deg", abduction.to_degrees());
    assert!(abduction.abs() > 1e-3 && abduction.abs() <= 20f64.to_radians());
}

/// The double pendulum swings up from hanging to upright and ends at rest there.
#[test]
fn double_pendulum_swings_up() {
    let (s, sol, _) = solved("scenarios/double_pendulum.toml");
    let end = sol.trajectory.u.last().unwrap();
    assert!((end[0] - 90f64.to_radians()).abs() < 1e-9 && end[1].abs() < 1e-9);
    let start = &sol.trajectory.u[0];
    assert!((start[0] + 90f64.to_radians()).abs() < 1e-15);
    // Both centres of mass rise: the upper rod's by 0.5 m (from -0.25 to +0.25 m), the
    // lower rod's by 1.5 m (from -0.75 to +0.75 m); each rod has 1 kg.
    let sys = &s.problem.system;
    let v0 = sys.potential(sol.trajectory.nodes[0].q.as_slice());
    let v1 = sys.potential(sol.trajectory.nodes.last().unwrap().q.as_slice());
    assert!(
        ((v1 - v0) - 9.81 * (0.5 + 1.5)).abs() < 1e-9,
        "potential rise {}",
        v1 - v0
    );
    // The physical optimum (N = 120: 3.876, N = 240: 3.883 with these joint bounds), not a
    // large-step root of the midpoint rule: resolved, the energy rise paid by the work of
    // the torques to 1 %, no body turning more than 30 deg in one step.
    let q = &sol.quality;
    println!("J = {:.6}, {:?}", sol.objective, q.warnings);
    assert!(
        (sol.objective - 3.88).abs() < 0.01 * 3.88,
        "J = {}",
        sol.objective
    );
    assert!(q.resolved, "{:?}", q.warnings);
    assert!(q.balance_rel < 0.01 && q.energy_change > 19.6);
    assert!(q.max_body_rotation_deg.iter().all(|&d| d <= 30.0));
}

/// A tree of 15 bodies on one base closes five fingertips on a cylinder at once.
#[test]
fn five_finger_hand_closes_on_a_cylinder() {
    use dmocc::ipopt::Problem;
    let (s, sol, _) = solved("scenarios/five_finger_hand.toml");
    assert_eq!(s.problem.system.bodies().len(), 15);
    assert_eq!(s.problem.system.dofs(), 15);
    let nlp = Transcription::new(s.problem.clone(), &sol.trajectory).unwrap();
    println!(
        "NLP: {} variables, {} constraints, {} Jacobian and {} Hessian nonzeros; solved in {:.2} s",
        nlp.num_variables(),
        nlp.num_constraints(),
        nlp.jacobian_structure().len(),
        nlp.hessian_structure().len(),
        sol.solve_seconds
    );
    let last = sol.trajectory.nodes.last().unwrap();
    let targets = s.problem.target.points();
    assert_eq!(targets.len(), 5);
    for (point, position) in targets {
        let x = point.position(last.q.as_slice());
        assert!((x - position).norm() < 1e-8, "{x:?} vs {position:?}");
        // On the cylinder of radius 0.02 m about the x-parallel axis through (y, z) = (0.045, 0.03).
        let r = ((x.y - 0.045).powi(2) + (x.z - 0.03).powi(2)).sqrt();
        // (the file gives the targets to the micrometre)
        assert!(
            (r - 0.02).abs() < 1e-6,
            "fingertip {r} m from the cylinder axis"
        );
    }
}

/// A free box turned by body torques (the redundant transcription): it ends at the target
/// orientation, its centre of mass stays put, and its world angular momentum is constant
/// on every step and jumps at each node by the body-torque impulse in world axes, to
/// rounding.
#[test]
fn free_body_reorientation_balances_angular_momentum() {
    use dmocc::mechanics::kinematics::{axis_rotation, geometry_rotation};
    use nalgebra::{DVector, Matrix3, Vector3};
    let (s, sol, _) = solved("scenarios/free_body_reorientation.toml");
    let p = &s.problem;
    let q: Vec<DVector<f64>> = sol.trajectory.nodes.iter().map(|n| n.q.clone()).collect();
    let target = axis_rotation::<f64>(
        &Vector3::new(0.2, 0.3, 1.0).normalize(),
        100f64.to_radians(),
    );
    let err = (geometry_rotation(&p.system, q.last().unwrap().as_slice(), 0) - target)
        .abs()
        .max();
    let drift = q
        .iter()
        .map(|q| Vector3::new(q[0], q[1], q[2]).norm())
        .fold(0.0f64, f64::max);
    let ld = dmocc::mechanics::MidpointLagrangian::new(&p.system, p.dt());
    let l = |k: usize| ld.angular_momentum(&q[k], &q[k + 1], &Vector3::zeros());
    let n = p.intervals;
    let scale = (0..n).map(|k| l(k).norm()).fold(0.0f64, f64::max);
    let mut worst = 0.0f64;
    for (k, qk) in q.iter().enumerate().take(n).skip(1) {
        let axes = Matrix3::from_columns(&[
            Vector3::new(qk[3], qk[4], qk[5]),
            Vector3::new(qk[6], qk[7], qk[8]),
            Vector3::new(qk[9], qk[10], qk[11]),
        ]);
        let t = |m: usize| {
            Vector3::new(
                sol.trajectory.tau[m][3],
                sol.trajectory.tau[m][4],
                sol.trajectory.tau[m][5],
            )
        };
        let impulse = axes * (t(k - 1) + t(k)) * (p.dt() / 2.0);
        worst = worst.max((l(k) - l(k - 1) - impulse).norm() / scale);
    }
    println!("orientation error {err:.1e}, centre of mass drift {drift:.1e} m, max |L| {scale:.3e} N m s, balance defect {worst:.1e}");
    assert!(err < 1e-8 && drift < 1e-12 && scale > 1e-3);
    assert!(worst < 1e-12, "{worst:e}");
}

/// The lower rod's end reaches straight above the hanging chain (a singular start for
/// inverse kinematics), within the per-step bound, at rest.
#[test]
fn double_pendulum_reaches_straight_up() {
    let (s, sol, r) = solved("scenarios/double_pendulum_reach_up.toml");
    let tip = tip_path(&s, &sol);
    let end = tip.last().unwrap();
    assert!(
        (end - nalgebra::Vector3::new(0.0, 0.0, 0.95)).norm() < 1e-8,
        "{end:?} {r:?}"
    );
    assert!(sol
        .quality
        .max_joint_step
        .iter()
        .all(|&d| d <= 30f64.to_radians() * (1.0 + 1e-9)));
}
