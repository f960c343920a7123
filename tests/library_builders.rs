//! The builders reach what the scenario files say: the free-body scenario built in code
//! (free joint helper, orientation target, BodyId in both builders) equals the file field
//! by field; a half-space and several targets built in code equal their scenario form; a
//! problem solves without a progress closure.
use dmocc::mechanics::builder::{SystemBuilder, BASE};
use dmocc::mechanics::{Matter, Shape};
use dmocc::nalgebra::Vector3;
use dmocc::ocp::builder::ProblemBuilder;
use dmocc::ocp::solve::SolveOptions;
use std::path::Path;

fn scenario(name: &str) -> dmocc::scenario::Scenario {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name);
    dmocc::scenario::load(&p).unwrap()
}

fn assert_same(code: &dmocc::ocp::OptimalControlProblem, file: &dmocc::ocp::OptimalControlProblem) {
    assert_eq!(code.system.mass_diagonal(), file.system.mass_diagonal());
    assert_eq!(code.system.joints(), file.system.joints());
    assert_eq!(code.system.gravity, file.system.gravity);
    assert_eq!(
        (code.duration, code.intervals),
        (file.duration, file.intervals)
    );
    assert_eq!(code.initial, file.initial);
    assert_eq!(code.initial_momentum, file.initial_momentum);
    assert_eq!(code.final_momentum, file.final_momentum);
    assert_eq!(code.joint_bounds, file.joint_bounds);
    assert_eq!(code.torque_bounds, file.torque_bounds);
    assert_eq!(code.path_constraints, file.path_constraints);
    assert_eq!(code.criterion.name(), file.criterion.name());
}

#[test]
fn the_free_body_from_code_equals_the_scenario_file() {
    let file = scenario("free_body_reorientation.toml");
    let mut system = SystemBuilder::new([0.0, 0.0, 0.0]);
    let body = system
        .body(
            "box",
            Shape::Box {
                size: [0.3, 0.2, 0.1],
            },
            Matter::Mass(1.0),
        )
        .unwrap();
    let j = system.free("free", BASE, body);
    system.joint_points(j, [0.0; 3], [0.0, 0.1, 0.0]);
    let mut bounds = vec![(0.0, 0.0); 3];
    bounds.extend([(-0.2, 0.2); 3]);
    let code = ProblemBuilder::new(system.build().unwrap(), 2.0, 40)
        .final_orientation(body, [0.2, 0.3, 1.0], 100.0)
        .torque_bounds(&bounds)
        .criterion("min_effort")
        .build()
        .unwrap();
    assert_same(&code, &file.problem);
    // The orientation targets agree to rounding (the file normalises the axis the same way).
    match (&code.target, &file.problem.target) {
        (
            dmocc::ocp::Target::Orientation {
                body: a,
                rotation: ra,
            },
            dmocc::ocp::Target::Orientation {
                body: b,
                rotation: rb,
            },
        ) => {
            assert_eq!(a, b);
            assert!((ra - rb).abs().max() < 1e-15, "{ra} {rb}");
        }
        other => panic!("{other:?}"),
    }
}

fn finger_in_code() -> (SystemBuilder, [dmocc::mechanics::builder::BodyId; 3]) {
    let mut s = SystemBuilder::new([0.0, 0.0, -9.81]);
    let rho = Matter::Density(1100.0);
    let p = s
        .body(
            "proximal",
            Shape::Cylinder {
                length: 0.0466,
                radius: 0.01,
            },
            rho,
        )
        .unwrap();
    let m = s
        .body(
            "medial",
            Shape::Cylinder {
                length: 0.0272,
                radius: 0.009,
            },
            rho,
        )
        .unwrap();
    let d = s
        .body(
            "distal",
            Shape::Cone {
                length: 0.0184,
                radius: 0.008,
                apex_first: false,
            },
            rho,
        )
        .unwrap();
    s.revolute("mcp", BASE, p, [1.0, 0.0, 0.0]);
    s.revolute("pip", p, m, [1.0, 0.0, 0.0]);
    s.revolute("dip", m, d, [1.0, 0.0, 0.0]);
    (s, [p, m, d])
}

#[test]
fn half_spaces_boxes_and_several_targets_reach_the_problem() {
    let (s, [_, _, d]) = finger_in_code();
    let tip = [0.0, 0.0184, 0.0];
    let problem = ProblemBuilder::new(s.build().unwrap(), 1.0, 20)
        .final_points(&[(d, tip, [0.0, 0.049, 0.04])])
        .half_space(d, tip, [0.0, 2.0, 0.0], 0.08)
        .point_box(
            d,
            tip,
            [f64::NEG_INFINITY, -1.0, f64::NEG_INFINITY],
            [f64::INFINITY, 1.0, 0.5],
        )
        .initial_free()
        .final_momentum(None)
        .criterion("min_jerk")
        .build()
        .unwrap();
    // The half-space is normalised (normal 2 e_y, offset 0.08 -> e_y . x >= 0.04), the box
    // gives one row per bounded component (y and z), as the scenario files do.
    assert_eq!(problem.path_constraints.len(), 3);
    let h = &problem.path_constraints[0];
    assert_eq!(
        (h.direction, h.lower, h.upper),
        (Vector3::y(), 0.04, f64::INFINITY)
    );
    assert_eq!(problem.path_constraints[1].direction, Vector3::y());
    assert_eq!(problem.path_constraints[2].direction, Vector3::z());
    assert_eq!(
        (
            problem.path_constraints[2].lower,
            problem.path_constraints[2].upper
        ),
        (f64::NEG_INFINITY, 0.5)
    );
    assert!(problem.initial.free);
    assert_eq!(problem.final_momentum, None);
    assert_eq!(problem.target.points().len(), 1);
    // The jerk criterion found its body point among several targets.
    assert_eq!(problem.criterion.name(), "min_jerk");
    // The base names no body: an error at build, not a panic.
    let (s, _) = finger_in_code();
    let err = ProblemBuilder::new(s.build().unwrap(), 1.0, 20)
        .final_point(BASE, tip, [0.0; 3])
        .build()
        .unwrap_err();
    assert!(err.to_string().contains("base"), "{err}");
}

#[test]
fn a_problem_solves_without_a_progress_closure() {
    let (s, [_, _, d]) = finger_in_code();
    let problem = ProblemBuilder::new(s.build().unwrap(), 1.0, 20)
        .final_point(d, [0.0, 0.0184, 0.0], [0.0, 0.049, 0.04])
        .joint_bounds_deg(&[(-45.0, 45.0), (0.0, 100.0), (0.0, 70.0)])
        .torque_bounds(&[(-1.0, 1.0); 3])
        .criterion("min_torque_change")
        .build()
        .unwrap();
    let solution = problem.solve(&SolveOptions::default()).unwrap();
    assert_eq!(solution.status, dmocc::ipopt::Status::Succeeded);
    // The tip reaches the target: the trajectory's last node, through the target point.
    let (point, target) = problem.target.points()[0];
    let x = point.position(solution.trajectory.nodes.last().unwrap().q.as_slice());
    assert!((x - target).norm() < 1e-8, "{}", (x - target).norm());
}
