//! The discretisation-quality section tells a resolved optimum from one that exploits the
//! grid, and the default per-step bound keeps swing-ups on shoulders of every kind from
//! exploiting the midpoint rule's large-step roots.
use dmocc::ipopt::Status;
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::solve::{solve, SolveOptions};
use dmocc::scenario;

/// A double pendulum swing-up with a shoulder of the given kind (revolute, universal or
/// spherical), hanging to upright, rest to rest, minimum effort, on N = 120.
fn swing_up(shoulder: &str) -> String {
    let (kind, initial, target) = match shoulder {
        "universal" => (
            "type = \"universal\"\naxis = [1.0, 0.0, 0.0]\nsecond_axis = [0.0, 0.0, 1.0]",
            "[-90.0, 0.0]",
            "[90.0, 0.0, 0.0]",
        ),
        "spherical" => (
            "type = \"spherical\"",
            "[-90.0, 0.0, 0.0]",
            "[90.0, 0.0, 0.0, 0.0]",
        ),
        _ => (
            "type = \"revolute\"\naxis = [1.0, 0.0, 0.0]",
            "-90.0",
            "[90.0, 0.0]",
        ),
    };
    format!(
        r#"
name = "swing_up"
gravity = [0.0, 0.0, -9.81]
[[bodies]]
name = "upper"
shape = {{ type = "cylinder", length = 0.5, radius = 0.02 }}
mass = 1.0
[[bodies]]
name = "lower"
shape = {{ type = "cylinder", length = 0.5, radius = 0.02 }}
mass = 1.0
[[joints]]
name = "shoulder"
{kind}
parent = "base"
child = "upper"
initial_deg = {initial}
[[joints]]
name = "elbow"
type = "revolute"
parent = "upper"
child = "lower"
axis = [1.0, 0.0, 0.0]
initial_deg = 0.0
bounds_deg = [-170.0, 170.0]
[time]
duration = 2.0
intervals = 120
[target]
configuration_deg = {target}
[criterion]
name = "min_effort"
[solver]
starts = 4
"#
    )
}

/// A swing-up on a shoulder of any kind ends in a physical motion: no body turns more than
/// 30 deg in one step, the replay finds the motion again, and the energy the arm gains
/// (19.62 J of potential energy) is what the torques do, to 1 %. On a spherical shoulder
/// the bounds on the rotation-vector components alone let the optimiser spin the rods by
/// about 42 deg per step (J = 0.82, 10 windows without a replay root); the bound on each
/// body's rotation per step excludes that. The spherical optimum then whirls with the
/// bound active (the quality section says that the grid limits it).
#[test]
fn swing_ups_on_every_shoulder_kind_are_physical() {
    let s = scenario::parse(&swing_up("spherical"), "swing_up.toml").unwrap();
    let sol = solve(&s.problem, None, &s.options, &mut |_, _| true).unwrap();
    let q = &sol.quality;
    println!(
        "spherical: {} J = {:.6}, balance {:.3} %, largest body step {:?} deg, {:?}",
        sol.status,
        sol.objective,
        100.0 * q.balance_rel,
        q.max_body_rotation_deg,
        q.warnings
    );
    assert_eq!(sol.status, Status::Succeeded);
    assert!((q.energy_change - 19.62).abs() < 1e-9);
    assert!(
        q.balance_rel < 0.01 && q.balance_max_rel < 0.01,
        "{:?}",
        q.warnings
    );
    assert!(q.max_body_rotation_deg.iter().all(|&d| d <= 30.0 + 1e-6));
    assert_eq!(q.replay_failures, 0);
    assert!(q.replay_deviation < 1e-6);
    for shoulder in ["revolute", "universal"] {
        let s = scenario::parse(&swing_up(shoulder), "swing_up.toml").unwrap();
        let sol = solve(&s.problem, None, &s.options, &mut |_, _| true).unwrap();
        let q = &sol.quality;
        println!(
            "{shoulder}: {} J = {:.6}, balance {:.3} %, largest body step {:?} deg, warnings {:?}",
            sol.status,
            sol.objective,
            100.0 * q.balance_rel,
            q.max_body_rotation_deg,
            q.warnings
        );
        assert_eq!(sol.status, Status::Succeeded, "{shoulder}");
        assert!((q.energy_change - 19.62).abs() < 1e-9, "{shoulder}");
        assert!(q.balance_rel < 0.01, "{shoulder}: {:?}", q.warnings);
        assert!(
            q.max_body_rotation_deg.iter().all(|&d| d <= 30.0 + 1e-6),
            "{shoulder}: {:?}",
            q.max_body_rotation_deg
        );
    }
}

/// The canonical finger solves the spec's problem (no per-step bound); at N = 50 the
/// min_effort optimum turns the DIP joint about 70 deg in one step and its work-energy
/// balance is off by several per cent: the quality section says it is under-resolved. The
/// smooth min_torque_change optimum is resolved.
#[test]
fn the_quality_section_flags_the_under_resolved_finger() {
    let options = SolveOptions {
        starts: 8,
        ..SolveOptions::default()
    };
    let p = index_finger_problem("min_effort", 50).unwrap();
    assert_eq!(p.max_step, None);
    let sol = solve(&p, None, &options, &mut |_, _| true).unwrap();
    let q = &sol.quality;
    println!(
        "min_effort N = 50: J = {:.10e}, balance {:.2} %, steps {:?} rad, {:?}",
        sol.objective,
        100.0 * q.balance_rel,
        q.max_joint_step,
        q.warnings
    );
    assert!(!q.resolved);
    assert!(q.balance_rel > 0.01);
    assert!(q.max_joint_step[2].to_degrees() > 60.0);
    let p = index_finger_problem("min_torque_change", 50).unwrap();
    let sol = solve(&p, None, &SolveOptions::default(), &mut |_, _| true).unwrap();
    println!(
        "min_torque_change N = 50: balance {:.3} %, {:?}",
        100.0 * sol.quality.balance_rel,
        sol.quality.warnings
    );
    assert!(sol.quality.balance_rel < 1e-3);
    assert!(sol.quality.max_body_rotation_deg.iter().all(|&d| d < 10.0));
}

/// The work-energy balance is a second-order quantity: on a smooth rest-to-rest motion
/// (the free body turned by body torques) doubling N divides the imbalance by about 4.
#[test]
fn the_balance_converges_at_second_order() {
    let base = std::fs::read_to_string("scenarios/free_body_reorientation.toml").unwrap();
    let balance = |n: usize| {
        let text = base.replace("intervals = 40", &format!("intervals = {n}"));
        let s = scenario::parse(&text, "free_body_reorientation.toml").unwrap();
        let sol = solve(&s.problem, None, &s.options, &mut |_, _| true).unwrap();
        assert_eq!(sol.status, Status::Succeeded);
        sol.quality.balance_abs
    };
    let (a, b, c) = (balance(20), balance(40), balance(80));
    println!("imbalance {a:.3e}, {b:.3e}, {c:.3e} J");
    for ratio in [a / b, b / c] {
        assert!((3.0..5.0).contains(&ratio), "ratio {ratio}");
    }
}
