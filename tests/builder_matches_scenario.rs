//! The builder API and the TOML scenario format make exactly the same problem.
use dmocc::mechanics::builder::{SystemBuilder, BASE};
use dmocc::mechanics::{Matter, Shape};
use dmocc::ocp::builder::ProblemBuilder;
use std::path::Path;

#[test]
fn double_pendulum_from_code_equals_the_scenario_file() {
    let rod = Shape::Cylinder {
        length: 0.5,
        radius: 0.02,
    };
    let mut b = SystemBuilder::new([0.0, 0.0, -9.81]);
    let upper = b.body("upper", rod.clone(), Matter::Mass(1.0)).unwrap();
    let lower = b.body("lower", rod, Matter::Mass(1.0)).unwrap();
    b.revolute("shoulder", BASE, upper, [1.0, 0.0, 0.0]);
    b.revolute("elbow", upper, lower, [1.0, 0.0, 0.0]);
    let code = ProblemBuilder::new(b.build().unwrap(), 2.0, 120)
        .initial_deg(&[-90.0, 0.0])
        .final_configuration_deg(&[90.0, 0.0])
        .joint_bounds_deg(&[(-170.0, 170.0), (-170.0, 170.0)]) // an arm: no whirling round
        .torque_bounds(&[(-20.0, 20.0), (-10.0, 10.0)])
        .criterion("min_effort")
        .build()
        .unwrap();
    let file = dmocc::scenario::load(Path::new("scenarios/double_pendulum.toml"))
        .unwrap()
        .problem;
    assert_eq!(code.system.mass_diagonal(), file.system.mass_diagonal());
    assert_eq!(code.system.joints(), file.system.joints());
    assert_eq!(code.system.gravity, file.system.gravity);
    assert_eq!(
        (code.duration, code.intervals),
        (file.duration, file.intervals)
    );
    assert_eq!(code.initial, file.initial);
    assert_eq!(code.target, file.target);
    assert_eq!(code.joint_bounds, file.joint_bounds);
    assert_eq!(code.torque_bounds, file.torque_bounds);
    assert_eq!(
        (code.initial_momentum, code.final_momentum),
        (file.initial_momentum, file.final_momentum)
    );
    assert_eq!(code.criterion.name(), file.criterion.name());
}

#[test]
fn an_unknown_criterion_is_an_error() {
    let mut b = SystemBuilder::new([0.0, 0.0, -9.81]);
    let rod = b
        .body(
            "rod",
            Shape::Sphere { radius: 0.1 },
            Matter::Density(1000.0),
        )
        .unwrap();
    b.revolute("hinge", BASE, rod, [1.0, 0.0, 0.0]);
    let err = ProblemBuilder::new(b.build().unwrap(), 1.0, 10)
        .criterion("min_fun")
        .build()
        .unwrap_err();
    assert!(err.to_string().contains("min_fun"), "{err}");
}
