//! The multiplier transcription (director coordinates q_n, constraint-force multipliers
//! lambda_n, the DEL in director coordinates): its pieces against the null space
//! mechanics, exact derivatives, and the reduced transcription's optima, on the index
//! finger and on a spatial tree that is not a finger (revolute, universal and fixed joints,
//! two branches).
mod derivative_common;

use derivative_common::{assert_exact, perturbed_start};
use dmocc::mechanics::builder::{SystemBuilder, BASE};
use dmocc::mechanics::{BodyPoint, Matter, MultibodySystem, Shape};
use dmocc::nalgebra::{DVector, Vector3};
use dmocc::ocp::builder::ProblemBuilder;
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::multipliers::constraint_forms::ConstraintForms;
use dmocc::ocp::multipliers::joint_torques::JointTorques;
use dmocc::ocp::multipliers::MultiplierTranscription;
use dmocc::ocp::solve::{solve, SolveOptions, TranscriptionKind};
use dmocc::ocp::OptimalControlProblem;

/// A spatial tree: an upper arm on a revolute joint (x), a forearm on a universal joint
/// (z in the arm, x in the forearm), a hand welded to it, and a side link on the arm
/// (revolute about y).
fn spatial_tree() -> MultibodySystem {
    let mut s = SystemBuilder::new([0.0, 0.0, -9.81]);
    let rod = |l: f64| Shape::Cylinder {
        length: l,
        radius: 0.1 * l,
    };
    let arm = s.body("arm", rod(0.3), Matter::Mass(2.0)).unwrap();
    let fore = s.body("fore", rod(0.25), Matter::Mass(1.2)).unwrap();
    let hand = s.body("hand", rod(0.1), Matter::Mass(0.4)).unwrap();
    let side = s.body("side", rod(0.15), Matter::Mass(0.5)).unwrap();
    s.revolute("shoulder", BASE, arm, [1.0, 0.0, 0.0]);
    s.universal("elbow", arm, fore, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]);
    s.fixed("wrist", fore, hand);
    s.revolute("side", arm, side, [0.0, 1.0, 0.0]);
    s.build().unwrap()
}

/// The tree moving its hand's far end from rest to where u* = (0.4, 0.3, -0.2, 0.5) rad
/// puts it, at rest, under `criterion`, without per-step bounds (the multiplier
/// transcription has none for universal joints; the finger's case below has them).
fn tree_problem(criterion: &str, intervals: usize) -> OptimalControlProblem {
    let system = spatial_tree();
    let hand = system.body_index("hand").unwrap();
    let tip = [0.0, 0.1, 0.0];
    let point = BodyPoint::new(&system, hand, &Vector3::from(tip));
    let goal = point.position(&system.configuration_of(&[0.4, 0.3, -0.2, 0.5]));
    let mut p = ProblemBuilder::new(system, 0.8, intervals)
        .final_point(hand, tip, goal.into())
        .joint_bounds_deg(&[(-120.0, 120.0), (0.0, 0.0), (0.0, 0.0), (-90.0, 90.0)])
        .max_step_deg(None)
        .criterion(criterion)
        .build()
        .unwrap();
    // The universal elbow unbounded (the transcription bounds revolute angles only).
    p.joint_bounds[1] = (f64::NEG_INFINITY, f64::INFINITY);
    p.joint_bounds[2] = (f64::NEG_INFINITY, f64::INFINITY);
    p
}

/// A configuration off the constraint manifold: F(u) plus seeded noise.
fn noisy_configuration(system: &MultibodySystem, seed: u64) -> Vec<f64> {
    let u: Vec<f64> = (0..system.dofs()).map(|i| 0.3 + 0.2 * i as f64).collect();
    let mut q = system.configuration_of(&u);
    let mut s = seed | 1;
    for v in q.iter_mut() {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        *v += 0.1 * ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
    }
    q
}

#[test]
fn the_constraint_forms_reproduce_g_and_its_jacobian_off_the_manifold() {
    for system in [
        spatial_tree(),
        index_finger_problem("min_effort", 2).unwrap().system,
    ] {
        let forms = ConstraintForms::new(&system);
        let q = noisy_configuration(&system, 7);
        let dense = system.constraint_jacobian(&q);
        let g = system.constraint_values(&q);
        let g0 = system.constraint_values(&vec![0.0; q.len()]);
        let mut worst = 0.0f64;
        for (r, form) in forms.rows.iter().enumerate() {
            let mut grad = vec![0.0; form.coords.len()];
            form.gradient(&q, &mut grad);
            let mut row = DVector::zeros(q.len());
            for (&a, &v) in form.coords.iter().zip(&grad) {
                row[a] = v;
            }
            worst = worst.max((row.transpose() - dense.row(r)).amax());
            // g_r(q) = g_r(0) + l . q + 1/2 q^T H q.
            let lq: f64 = form
                .coords
                .iter()
                .zip(&form.linear)
                .map(|(&a, l)| l * q[a])
                .sum();
            let qhq: f64 = form
                .hessian
                .iter()
                .map(|&(i, j, v)| v * q[form.coords[i]] * q[form.coords[j]])
                .sum();
            worst = worst.max((g0[r] + lq + 0.5 * qhq - g[r]).abs());
        }
        println!("{} rows, largest deviation {worst:.1e}", forms.rows.len());
        assert!(worst < 1e-14, "largest deviation {worst:e}");
    }
}

#[test]
fn the_torque_couples_are_conjugate_to_the_joint_coordinates() {
    // P(q)^T B(q)^T c = c on the manifold, at configurations across the joints' ranges.
    for system in [
        spatial_tree(),
        index_finger_problem("min_effort", 2).unwrap().system,
    ] {
        let torques = JointTorques::new(&system).unwrap();
        let d = system.dofs();
        let mut worst = 0.0f64;
        for k in 0..5 {
            let u: Vec<f64> = (0..d).map(|i| 0.7 * ((k * d + i) as f64).sin()).collect();
            let q = system.configuration_of(&u);
            let c: Vec<f64> = (0..d)
                .map(|i| 1.0 + 0.5 * ((3 * i + k) as f64).cos())
                .collect();
            let mut f = vec![0.0; q.len()];
            torques.add_forces(&q, &c, &mut f);
            let back = system.null_space(&q).tr_mul(&DVector::from_vec(f));
            for i in 0..d {
                worst = worst.max((back[i] - c[i]).abs());
            }
        }
        println!("largest |P^T B^T c - c| = {worst:.1e}");
        assert!(worst < 1e-13, "{worst:e}");
    }
}

#[test]
fn multiplier_derivatives_are_exact() {
    let cases = [
        ("finger, min_torque_change, step bounds", {
            let mut p = index_finger_problem("min_torque_change", 6).unwrap();
            p.max_step = Some(30f64.to_radians());
            p
        }),
        (
            "finger, min_effort",
            index_finger_problem("min_effort", 6).unwrap(),
        ),
        ("tree, min_effort", tree_problem("min_effort", 5)),
        (
            "tree, min_torque_change",
            tree_problem("min_torque_change", 5),
        ),
    ];
    for (label, p) in cases {
        let mut nlp = MultiplierTranscription::new(p.clone(), &default_guess(&p)).unwrap();
        // The start has zero multipliers: move every variable (the multipliers by 1e-2).
        let x = perturbed_start(&nlp, 0.02, 0.5, 29);
        let report = assert_exact(&mut nlp, &x, 1e-6, label);
        assert!(report.jacobian.checked > 300, "{label}: {report}");
    }
}

/// Solves `p` in both transcriptions at tol 1e-10 and returns (objective relative
/// difference, largest joint-angle difference [rad]).
fn against_reduced(p: &OptimalControlProblem) -> (f64, f64) {
    let mut options = SolveOptions::default();
    options.settings.tol = 1e-10;
    let reduced = solve(p, None, &options, &mut |_, _| true).unwrap();
    options.transcription = TranscriptionKind::Multipliers;
    let multipliers = solve(p, None, &options, &mut |_, _| true).unwrap();
    assert!(reduced.status.is_success(), "reduced: {}", reduced.status);
    assert!(
        multipliers.status.is_success(),
        "multipliers: {}",
        multipliers.status
    );
    let rel = (multipliers.objective - reduced.objective).abs() / reduced.objective.abs();
    let du = reduced
        .trajectory
        .u
        .iter()
        .flatten()
        .zip(multipliers.trajectory.u.iter().flatten())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!(
        "reduced J = {:.12e} ({} iterations), multipliers J = {:.12e} ({} iterations): {rel:.1e} relative, {du:.1e} rad",
        reduced.objective, reduced.iterations, multipliers.objective, multipliers.iterations
    );
    (rel, du)
}

#[test]
fn the_multiplier_transcription_reaches_the_reduced_optimum_on_the_finger() {
    let (rel, du) = against_reduced(&index_finger_problem("min_torque_change", 30).unwrap());
    assert!(rel < 1e-8 && du < 1e-5, "{rel:e}, {du:e} rad");
}

#[test]
fn the_multiplier_transcription_reaches_the_reduced_optimum_on_a_spatial_tree() {
    let (rel, du) = against_reduced(&tree_problem("min_torque_change", 20));
    assert!(rel < 1e-8 && du < 1e-5, "{rel:e}, {du:e} rad");
}

#[test]
fn problems_the_multiplier_transcription_cannot_take_are_refused_with_the_reason() {
    let refused = |p: &OptimalControlProblem| match MultiplierTranscription::new(
        p.clone(),
        &default_guess(p),
    ) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    };
    let jerk = index_finger_problem("min_jerk", 6).unwrap();
    assert!(
        refused(&jerk).contains("not `min_jerk`"),
        "{}",
        refused(&jerk)
    );
    let ke = index_finger_problem("min_kinetic_energy", 6).unwrap();
    assert!(refused(&ke).contains("not `min_kinetic_energy`"));
    let mut bounded = tree_problem("min_effort", 5);
    bounded.joint_bounds[1] = (-1.0, 1.0);
    let why = refused(&bounded);
    assert!(why.contains("joint `elbow` is universal"), "{why}");
    let mut wide = tree_problem("min_effort", 5);
    wide.joint_bounds[0] = (-4.0, 4.0);
    let why = refused(&wide);
    assert!(
        why.contains("joint `shoulder`") && why.contains("inside (-180, 180)"),
        "{why}"
    );
}

#[test]
fn a_scenario_asking_for_what_the_multiplier_transcription_lacks_is_refused_at_its_field() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("multiplier_scenarios");
    std::fs::create_dir_all(&dir).unwrap();
    let scenarios = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let with_multipliers = |name: &str| {
        let text = std::fs::read_to_string(scenarios.join(name)).unwrap();
        let text = text.replacen(
            "[solver]\n",
            "[solver]\ntranscription = \"multipliers\"\n",
            1,
        );
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        dmocc::scenario::load(&path)
    };
    // The finger (revolute joints, a point target) is taken.
    let finger = with_multipliers("index_finger.toml").unwrap();
    assert_eq!(finger.options.transcription, TranscriptionKind::Multipliers);
    for (name, reason) in [
        ("index_finger_universal.toml", "joint `mcp` is universal"),
        ("double_pendulum.toml", "point targets or none"),
        ("index_finger_muscles.toml", "torque-driven problems only"),
    ] {
        let Err(e) = with_multipliers(name) else {
            panic!("{name}: accepted");
        };
        let e = e.to_string();
        assert!(
            e.contains("field `solver.transcription`") && e.contains(reason),
            "{name}: {e}"
        );
        println!("{e}");
    }
}
