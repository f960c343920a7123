//! Every shipped scenario built in code with `SystemBuilder` and `ProblemBuilder` equals
//! the problem converted from its file, field by field and number by number (exact
//! equality: the builders convert degrees and normalise axes as the files do), together
//! with the solve options (transcription, settings, starts, seed); the muscle-driven
//! scenario's muscles, muscle criterion and bounds too. A difference names the first
//! differing field.
use dmocc::actuation::{MusclePath, MuscleSet, MuscleTendonUnit};
use dmocc::mechanics::builder::{BodyId, SystemBuilder, BASE};
use dmocc::mechanics::{Matter, MultibodySystem, Shape};
use dmocc::ocp::builder::ProblemBuilder;
use dmocc::ocp::criteria::{Criterion, MinEffort};
use dmocc::ocp::muscle_driven::{MuscleDrivenProblem, MuscleQuantity, MuscleTerm};
use dmocc::ocp::solve::{SolveOptions, TranscriptionKind};
use dmocc::ocp::OptimalControlProblem;
use std::path::Path;
use std::sync::Arc;

fn scenario(name: &str) -> dmocc::scenario::Scenario {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(format!("{name}.toml"));
    dmocc::scenario::load(&p).unwrap()
}

/// The first field in which `a` and `b` differ, as `field: a != b`.
fn differ<T: std::fmt::Debug + PartialEq>(field: &str, a: &T, b: &T) -> Option<String> {
    (a != b).then(|| format!("{field}: {a:?} != {b:?}"))
}

fn system_difference(a: &MultibodySystem, b: &MultibodySystem) -> Option<String> {
    if a.bodies().len() != b.bodies().len() {
        return differ("system.bodies.len", &a.bodies().len(), &b.bodies().len());
    }
    for (k, (x, y)) in a.bodies().iter().zip(b.bodies()).enumerate() {
        if let Some(d) = differ(&format!("system.bodies[{k}]"), x, y) {
            return Some(d);
        }
    }
    if a.joints().len() != b.joints().len() {
        return differ("system.joints.len", &a.joints().len(), &b.joints().len());
    }
    for (j, (x, y)) in a.joints().iter().zip(b.joints()).enumerate() {
        if let Some(d) = differ(&format!("system.joints[{j}]"), x, y) {
            return Some(d);
        }
    }
    differ("system.gravity", &a.gravity, &b.gravity)
        .or_else(|| differ("system.springs", &a.springs(), &b.springs()))
}

/// The criterion's terms as (weight, the term with its data, e.g. a jerk's body point).
fn terms(c: &Criterion) -> Vec<(f64, String)> {
    c.terms
        .iter()
        .map(|(w, t)| (*w, format!("{t:?}")))
        .collect()
}

/// The first field in which two problems (and their solve options) differ.
fn first_difference(
    (a, oa): (&OptimalControlProblem, &SolveOptions),
    (b, ob): (&OptimalControlProblem, &SolveOptions),
) -> Option<String> {
    system_difference(&a.system, &b.system)
        .or_else(|| differ("duration", &a.duration, &b.duration))
        .or_else(|| differ("intervals", &a.intervals, &b.intervals))
        .or_else(|| differ("initial", &a.initial, &b.initial))
        .or_else(|| differ("initial_momentum", &a.initial_momentum, &b.initial_momentum))
        .or_else(|| differ("final_momentum", &a.final_momentum, &b.final_momentum))
        .or_else(|| differ("target", &a.target, &b.target))
        .or_else(|| differ("joint_bounds", &a.joint_bounds, &b.joint_bounds))
        .or_else(|| differ("torque_bounds", &a.torque_bounds, &b.torque_bounds))
        .or_else(|| differ("criterion", &terms(&a.criterion), &terms(&b.criterion)))
        .or_else(|| differ("path_constraints", &a.path_constraints, &b.path_constraints))
        .or_else(|| differ("max_step", &a.max_step, &b.max_step))
        .or_else(|| {
            differ(
                "options.transcription",
                &oa.transcription,
                &ob.transcription,
            )
        })
        .or_else(|| differ("options.starts", &oa.starts, &ob.starts))
        .or_else(|| differ("options.seed", &oa.seed, &ob.seed))
        .or_else(|| differ("options.settings", &oa.settings, &ob.settings))
}

fn assert_same(name: &str, built: (OptimalControlProblem, SolveOptions)) {
    let file = scenario(name);
    if let Some(d) = first_difference((&built.0, &built.1), (&file.problem, &file.options)) {
        panic!("{name}: the problem built in code differs from the file: {d}");
    }
}

/// The options with Ipopt's tol = 1e-12 (the files' `[solver] tol = 1e-12`).
fn tight(mut options: SolveOptions) -> SolveOptions {
    options.settings.tol = 1e-12;
    options
}

fn starts(k: usize) -> SolveOptions {
    SolveOptions {
        starts: k,
        ..SolveOptions::default()
    }
}

fn cylinder(length: f64, radius: f64) -> Shape {
    Shape::Cylinder { length, radius }
}

fn cone(length: f64, radius: f64) -> Shape {
    Shape::Cone {
        length,
        radius,
        apex_first: false,
    }
}

const X: [f64; 3] = [1.0, 0.0, 0.0];

/// A three-phalanx finger (`prefix_proximal`, `_medial`, `_distal`) with revolute MCP,
/// PIP and DIP about x, the MCP at `at` on the base; returns the distal phalanx.
fn finger(s: &mut SystemBuilder, prefix: &str, dims: [(f64, f64); 3], at: [f64; 3]) -> BodyId {
    let rho = Matter::Density(1100.0);
    let name = |part: &str| {
        if prefix.is_empty() {
            part.to_string()
        } else {
            format!("{prefix}_{part}")
        }
    };
    let p = s.body(&name("proximal"), cylinder(dims[0].0, dims[0].1), rho);
    let m = s.body(&name("medial"), cylinder(dims[1].0, dims[1].1), rho);
    let d = s.body(&name("distal"), cone(dims[2].0, dims[2].1), rho);
    let (p, m, d) = (p.unwrap(), m.unwrap(), d.unwrap());
    let mcp = s.revolute(&name("mcp"), BASE, p, X);
    s.joint_points(mcp, at, [0.0; 3]);
    s.revolute(&name("pip"), p, m, X);
    s.revolute(&name("dip"), m, d, X);
    d
}

const FINGER: [(f64, f64); 3] = [(0.0466, 0.01), (0.0272, 0.009), (0.0184, 0.008)];
const FINGER_BOUNDS: [(f64, f64); 3] = [(-45.0, 45.0), (0.0, 100.0), (0.0, 70.0)];

/// The canonical index finger's problem (scenarios/index_finger.toml).
fn index_finger(max_step: Option<f64>) -> ProblemBuilder {
    let mut s = SystemBuilder::new([0.0, 0.0, -9.81]);
    let tip = finger(&mut s, "", FINGER, [0.0; 3]);
    let end = s.distal_end(tip).unwrap();
    ProblemBuilder::new(s.build().unwrap(), 1.0, 50)
        .joint_bounds_deg(&FINGER_BOUNDS)
        .torque_bounds(&[(-1.0, 1.0); 3])
        .max_step_deg(max_step)
        .initial_momentum(Some(vec![0.0; 3]))
        .final_momentum(Some(vec![0.0; 3]))
        .final_point(tip, end, [0.0, 0.049, 0.04])
        .criterion("min_effort")
}

#[test]
fn index_finger_in_code_equals_the_file() {
    let built = index_finger(None)
        .solve_options(starts(8))
        .build_with_options()
        .unwrap();
    assert_same("index_finger", built);
}

#[test]
fn index_finger_universal_in_code_equals_the_file() {
    let mut s = SystemBuilder::new([0.0, 0.0, -9.81]);
    let rho = Matter::Density(1100.0);
    let p = s.body("proximal", cylinder(0.0466, 0.01), rho).unwrap();
    let m = s.body("medial", cylinder(0.0272, 0.009), rho).unwrap();
    let d = s.body("distal", cone(0.0184, 0.008), rho).unwrap();
    s.universal("mcp", BASE, p, X, [0.0, 0.0, 1.0]);
    s.revolute("pip", p, m, X);
    s.revolute("dip", m, d, X);
    let end = s.distal_end(d).unwrap();
    let built = ProblemBuilder::new(s.build().unwrap(), 1.0, 50)
        .joint_bounds_deg(&[(-45.0, 45.0), (-20.0, 20.0), (0.0, 100.0), (0.0, 70.0)])
        .torque_bounds(&[(-1.0, 1.0); 4])
        .final_point(d, end, [0.015, 0.049, 0.04])
        .criterion("min_torque_change")
        .solve_options(tight(starts(2)))
        .build_with_options()
        .unwrap();
    assert_same("index_finger_universal", built);
}

/// The double pendulum of both pendulum scenarios.
fn pendulum() -> (SystemBuilder, BodyId) {
    let mut s = SystemBuilder::new([0.0, 0.0, -9.81]);
    let upper = s.body("upper", cylinder(0.5, 0.02), Matter::Mass(1.0));
    let lower = s.body("lower", cylinder(0.5, 0.02), Matter::Mass(1.0));
    let (upper, lower) = (upper.unwrap(), lower.unwrap());
    s.revolute("shoulder", BASE, upper, X);
    s.revolute("elbow", upper, lower, X);
    (s, lower)
}

#[test]
fn double_pendulum_in_code_equals_the_file() {
    let (s, _) = pendulum();
    let built = ProblemBuilder::new(s.build().unwrap(), 2.0, 120)
        .initial_deg(&[-90.0, 0.0])
        .joint_bounds_deg(&[(-170.0, 170.0); 2])
        .torque_bounds(&[(-20.0, 20.0), (-10.0, 10.0)])
        .final_configuration_deg(&[90.0, 0.0])
        .criterion("min_effort")
        .solve_options(starts(4))
        .build_with_options()
        .unwrap();
    assert_same("double_pendulum", built);
}

#[test]
fn double_pendulum_reach_up_in_code_equals_the_file() {
    let (s, lower) = pendulum();
    let end = s.distal_end(lower).unwrap();
    let built = ProblemBuilder::new(s.build().unwrap(), 2.0, 60)
        .initial_deg(&[-90.0, 0.0])
        .torque_bounds(&[(-20.0, 20.0), (-10.0, 10.0)])
        .final_point(lower, end, [0.0, 0.0, 0.95])
        .criterion("min_effort")
        .solve_options(starts(4))
        .build_with_options()
        .unwrap();
    assert_same("double_pendulum_reach_up", built);
}

#[test]
fn two_link_arm_in_code_equals_the_file() {
    let mut s = SystemBuilder::new([0.0; 3]);
    let upper = s.body("upper_arm", cylinder(0.30, 0.04), Matter::Mass(1.59));
    let fore = s.body("forearm", cylinder(0.33, 0.035), Matter::Mass(1.44));
    let (upper, fore) = (upper.unwrap(), fore.unwrap());
    s.revolute("shoulder", BASE, upper, X);
    s.revolute("elbow", upper, fore, X);
    let end = s.distal_end(fore).unwrap();
    let built = ProblemBuilder::new(s.build().unwrap(), 0.6, 60)
        .initial_deg(&[20.0, 100.0])
        .joint_bounds_deg(&[(-90.0, 180.0), (0.0, 160.0)])
        .final_point(fore, end, [0.0, -0.15, 0.40])
        .criterion("min_torque_change")
        .build_with_options()
        .unwrap();
    assert_same("two_link_arm", built);
}

#[test]
fn free_body_reorientation_in_code_equals_the_file() {
    let mut s = SystemBuilder::new([0.0; 3]);
    let size = [0.3, 0.2, 0.1];
    let body = s
        .body("box", Shape::Box { size }, Matter::Mass(1.0))
        .unwrap();
    let j = s.free("free", BASE, body);
    s.joint_points(j, [0.0; 3], [0.0, 0.1, 0.0]);
    let mut torques = vec![(0.0, 0.0); 3];
    torques.extend([(-0.2, 0.2); 3]);
    let built = ProblemBuilder::new(s.build().unwrap(), 2.0, 40)
        .torque_bounds(&torques)
        .final_orientation(body, [0.2, 0.3, 1.0], 100.0)
        .criterion("min_effort")
        .transcription(TranscriptionKind::Redundant)
        .build_with_options()
        .unwrap();
    assert_same("free_body_reorientation", built);
}

/// A digit of the hand: name, (length, radius) of its phalanges, where its MCP sits on the
/// base, and its fingertip's target.
type Digit = (&'static str, [(f64, f64); 3], [f64; 3], [f64; 3]);

#[test]
fn five_finger_hand_in_code_equals_the_file() {
    let mut s = SystemBuilder::new([0.0, 0.0, -9.81]);
    let fingers: [Digit; 5] = [
        (
            "thumb",
            [(0.04, 0.011), (0.032, 0.01), (0.025, 0.009)],
            [0.04, 0.0, -0.02],
            [0.04, 0.041527, 0.010304],
        ),
        (
            "index",
            [(0.0466, 0.01), (0.0272, 0.009), (0.0184, 0.008)],
            [0.02, 0.0, 0.0],
            [0.02, 0.045, 0.05],
        ),
        (
            "middle",
            [(0.0508, 0.01), (0.031, 0.009), (0.02, 0.008)],
            [0.0; 3],
            [0.0, 0.048473, 0.049696],
        ),
        (
            "ring",
            [(0.048, 0.0095), (0.0295, 0.0085), (0.0195, 0.0075)],
            [-0.02, 0.0, 0.0],
            [-0.02, 0.045, 0.05],
        ),
        (
            "little",
            [(0.038, 0.0085), (0.022, 0.0075), (0.018, 0.0065)],
            [-0.04, 0.0, 0.0],
            [-0.04, 0.03816, 0.048794],
        ),
    ];
    // Bodies first (the file lists them before the joints), then the joints.
    let rho = Matter::Density(1100.0);
    let mut ids = Vec::new();
    for (name, dims, ..) in &fingers {
        let mut part = |p: &str, shape| s.body(&format!("{name}_{p}"), shape, rho).unwrap();
        ids.push([
            part("proximal", cylinder(dims[0].0, dims[0].1)),
            part("medial", cylinder(dims[1].0, dims[1].1)),
            part("distal", cone(dims[2].0, dims[2].1)),
        ]);
    }
    let mut targets = Vec::new();
    for ((name, _, at, target), [p, m, d]) in fingers.iter().zip(&ids) {
        let mcp = s.revolute(&format!("{name}_mcp"), BASE, *p, X);
        s.joint_points(mcp, *at, [0.0; 3]);
        s.revolute(&format!("{name}_pip"), *p, *m, X);
        s.revolute(&format!("{name}_dip"), *m, *d, X);
        targets.push((*d, s.distal_end(*d).unwrap(), *target));
    }
    let bounds: Vec<(f64, f64)> = (0..5).flat_map(|_| FINGER_BOUNDS).collect();
    let built = ProblemBuilder::new(s.build().unwrap(), 1.0, 30)
        .joint_bounds_deg(&bounds)
        .torque_bounds(&[(-1.0, 1.0); 15])
        .final_points(&targets)
        .criterion("min_torque_change")
        .solve_options(tight(SolveOptions::default()))
        .build_with_options()
        .unwrap();
    assert_same("five_finger_hand", built);
}

#[test]
fn index_finger_muscles_in_code_equals_the_file() {
    // The skeleton: the canonical finger without the per-step bound (the file's
    // `max_step_deg = "off"`); its torque criterion is the file's zero-weight placeholder
    // (the muscle criterion is separate).
    let placeholder = Criterion {
        terms: vec![(0.0, Arc::new(MinEffort))],
    };
    let (base, options) = index_finger(None)
        .weighted_criterion(placeholder)
        .build_with_options()
        .unwrap();
    let unit = |name: &str, f_max: f64, l_opt: f64, alpha: f64, arms: [f64; 3]| {
        let path = MusclePath::ConstantMomentArms {
            length_at_zero: l_opt * f64::cos(alpha),
            moment_arms: arms.to_vec(),
        };
        MuscleTendonUnit::new(name, f_max, l_opt, alpha, path)
    };
    let muscles = MuscleSet::new(
        vec![
            unit("FDP", 197.3, 0.0749, 0.1222, [0.0101, 0.0098, 0.0065]),
            unit("FDS", 162.5, 0.0835, 0.1047, [0.0121, 0.0083, 0.0]),
            unit("EDC", 48.8, 0.0700, 0.0524, [-0.0087, -0.0052, -0.0036]),
            unit("EIP", 47.3, 0.0589, 0.1047, [-0.0092, -0.0065, -0.0027]),
            unit("LUM", 12.6, 0.0660, 0.0209, [0.0031, -0.0035, 0.0]),
            unit("UI", 84.0, 0.0150, 0.1606, [0.0036, -0.0025, 0.0]),
        ],
        3,
    );
    let code = MuscleDrivenProblem {
        base,
        muscles,
        muscle_terms: vec![MuscleTerm::new(MuscleQuantity::Excitation)],
        excitation_bounds: (0.01, 1.0),
        activation_bounds: (0.01, 1.0),
        reserves: None,
    };
    code.validate().unwrap();
    let file = scenario("index_finger_muscles");
    let muscle = file.muscles.as_ref().expect("the file has muscles");
    let d = first_difference((&code.base, &options), (&muscle.base, &file.options))
        .or_else(|| first_difference((&code.base, &options), (&file.problem, &file.options)))
        .or_else(|| differ("muscles", &code.muscles, &muscle.muscles))
        .or_else(|| differ("muscle_terms", &code.muscle_terms, &muscle.muscle_terms))
        .or_else(|| {
            differ(
                "excitation_bounds",
                &code.excitation_bounds,
                &muscle.excitation_bounds,
            )
        })
        .or_else(|| {
            differ(
                "activation_bounds",
                &code.activation_bounds,
                &muscle.activation_bounds,
            )
        })
        .or_else(|| differ("reserves", &code.reserves, &muscle.reserves));
    if let Some(d) = d {
        panic!("index_finger_muscles: the problem built in code differs from the file: {d}");
    }
}

#[test]
fn springs_dampers_and_weighted_terms_reach_the_problem_as_from_a_file() {
    // A scenario with what no shipped file uses: joint springs and dampers, a weighted
    // criterion, a jerk point other than the target, free momenta and u_0.
    let text = r#"
        gravity = [0.0, 0.0, -9.81]
        [[bodies]]
        name = "upper"
        shape = { type = "cylinder", length = 0.5, radius = 0.02 }
        mass = 1.0
        [[bodies]]
        name = "lower"
        shape = { type = "cylinder", length = 0.5, radius = 0.02 }
        mass = 1.0
        [[joints]]
        name = "shoulder"
        type = "revolute"
        parent = "base"
        child = "upper"
        axis = [1.0, 0.0, 0.0]
        initial_deg = -90.0
        stiffness = 2.5
        damping = 0.125
        rest_deg = -80.0
        [[joints]]
        name = "elbow"
        type = "revolute"
        parent = "upper"
        child = "lower"
        axis = [1.0, 0.0, 0.0]
        damping = 0.5
        [time]
        duration = 1.5
        intervals = 20
        max_step_deg = 12.5
        [boundary]
        initial_free = true
        initial_momentum = "free"
        final_momentum = [0.25, -0.5]
        [target]
        configuration_deg = [45.0, 10.0]
        [criterion]
        jerk_body = "upper"
        jerk_point = [0.0, 0.25, 0.0]
        terms = [{ name = "min_torque_change", weight = 2.0 }, { name = "min_jerk", weight = 1e-3 }]
        [solver]
        starts = 3
        seed = 7
        tol = 1e-7
        max_iter = 500
    "#;
    let file = dmocc::scenario::parse(text, "springs.toml").unwrap();
    let (mut s, _) = pendulum();
    let upper = 0usize; // a body by its index
    s.joint_spring(0, &[2.5], &[0.125], &[-80.0]);
    s.joint_spring(1, &[], &[0.5], &[]);
    let mut options = starts(3);
    options.seed = 7;
    options.settings.tol = 1e-7;
    options.settings.max_iter = 500;
    let built = ProblemBuilder::new(s.build().unwrap(), 1.5, 20)
        .initial_deg(&[-90.0, 0.0])
        .max_step_deg(Some(12.5))
        .initial_free()
        .initial_momentum(None)
        .final_momentum(Some(vec![0.25, -0.5]))
        .final_configuration_deg(&[45.0, 10.0])
        .criterion_point(upper, [0.0, 0.25, 0.0])
        .criterion_terms(&[(2.0, "min_torque_change"), (1e-3, "min_jerk")])
        .solve_options(options)
        .build_with_options()
        .unwrap();
    if let Some(d) = first_difference((&built.0, &built.1), (&file.problem, &file.options)) {
        panic!("the problem built in code differs from the file: {d}");
    }
    // The springs hold what the file says, in SI units (rest angles in radians).
    let springs = built.0.system.springs().expect("springs");
    assert_eq!(springs.stiffness, vec![2.5, 0.0]);
    assert_eq!(springs.damping, vec![0.125, 0.5]);
    assert_eq!(springs.rest, vec![(-80.0f64).to_radians(), 0.0]);
}

#[test]
fn the_builders_refuse_what_the_redundant_transcription_cannot_take() {
    // Springs (and path constraints, free u_0) are refused by the redundant transcription:
    // build says so instead of the solve.
    let (mut s, _) = pendulum();
    s.joint_spring(0, &[1.0], &[0.0], &[0.0]);
    let err = ProblemBuilder::new(s.build().unwrap(), 1.0, 10)
        .final_configuration_deg(&[10.0, 0.0])
        .transcription(TranscriptionKind::Redundant)
        .build()
        .unwrap_err();
    assert!(err.to_string().contains("redundant"), "{err}");
    // A spring list of the wrong length names the joint.
    let (mut s, _) = pendulum();
    s.joint_spring(1, &[1.0, 2.0], &[], &[]);
    let err = s.build().unwrap_err();
    assert!(err.to_string().contains("elbow"), "{err}");
}

#[test]
fn the_comparison_names_the_first_differing_field() {
    // The comparison is not blind: one torque bound changed in code is reported by field.
    let file = scenario("index_finger");
    let (problem, options) = index_finger(None)
        .torque_bounds(&[(-1.0, 1.0), (-1.0, 1.0), (-1.0, 0.5)])
        .solve_options(starts(8))
        .build_with_options()
        .unwrap();
    let d = first_difference((&problem, &options), (&file.problem, &file.options)).unwrap();
    assert!(d.starts_with("torque_bounds:"), "{d}");
    // So is a per-step bound left at its default (the file switches it off).
    let (problem, options) = index_finger(Some(30.0))
        .solve_options(starts(8))
        .build_with_options()
        .unwrap();
    let d = first_difference((&problem, &options), (&file.problem, &file.options)).unwrap();
    assert!(d.starts_with("max_step:"), "{d}");
}
