//! The scenario file `scenarios/index_finger.toml` describes exactly the spec's problem,
//! the same one `dmocc::ocp::index_finger` builds in code.
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::Target;
use dmocc::scenario;
use std::path::Path;

#[test]
fn scenario_file_matches_the_problem_built_in_code() {
    let s = scenario::load(Path::new("scenarios/index_finger.toml")).unwrap();
    let p = index_finger_problem("min_effort", 50).unwrap();
    let q = &s.problem;
    assert_eq!(q.intervals, 50);
    assert_eq!(q.duration, 1.0);
    assert_eq!(q.joint_bounds, p.joint_bounds);
    assert_eq!(q.torque_bounds, p.torque_bounds);
    assert_eq!(q.initial, p.initial);
    assert_eq!(q.initial_momentum, p.initial_momentum);
    assert_eq!(q.final_momentum, p.final_momentum);
    assert_eq!(q.target, p.target);
    assert_eq!(q.system.mass_diagonal(), p.system.mass_diagonal());
    assert_eq!(q.system.gravity, p.system.gravity);
    let u = [0.3, 0.7, 0.5];
    assert_eq!(q.system.configuration_of(&u), p.system.configuration_of(&u));
    assert_eq!(q.criterion.name(), "min_effort");
    assert_eq!(s.dof_names, ["mcp", "pip", "dip"]);
    let Target::Point { position, .. } = &q.target else {
        panic!("point target")
    };
    assert_eq!(position.as_slice(), &[0.0, 0.049, 0.04]);
}
