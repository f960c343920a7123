//! The muscle-driven problem on the redundant transcription (director coordinates q_n,
//! g(q_n) = 0, the DEL premultiplied by the director-built null space, the joint angles of
//! the muscle paths read back from the directors): exact derivatives (central differences
//! and Ipopt's derivative checker), the same optimum as the reduced transcription, and the
//! refusals.
use dmocc::actuation::{Monomial, MusclePath, MuscleTendonUnit};
mod derivative_common;
use derivative_common::assert_exact;
use dmocc::ipopt::{Problem, Scaled, Settings, Status};
use dmocc::ocp::criteria::criterion_by_name;
use dmocc::ocp::muscle_driven::finger::index_finger_muscle_problem;
use dmocc::ocp::muscle_driven::{
    default_start, solve_muscle_driven_with, MuscleDrivenNlp, MuscleDrivenProblem, MuscleQuantity,
    MuscleSolution, MuscleTerm, Reserves,
};
use dmocc::ocp::solve::{SolveOptions, TranscriptionKind};

const REDUNDANT: TranscriptionKind = TranscriptionKind::Redundant;
const REDUCED: TranscriptionKind = TranscriptionKind::Reduced;

fn perturbed(x: &[f64], seed: u64, lo: &[f64], hi: &[f64]) -> Vec<f64> {
    let mut s = seed | 1;
    x.iter()
        .enumerate()
        .map(|(i, v)| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let r = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            (v + 0.1 * r * (0.05 + v.abs())).clamp(lo[i].max(-1e3), hi[i].min(1e3))
        })
        .collect()
}

/// A seventh muscle with a polynomial path l_MT(u) - l_ts (posture-dependent moment arms).
fn polynomial_muscle() -> MuscleTendonUnit {
    let term = |c: f64, e: [u32; 3]| Monomial {
        coefficient: c,
        exponents: e.to_vec(),
    };
    MuscleTendonUnit::new(
        "POLY",
        60.0,
        0.06,
        0.1,
        MusclePath::Polynomial {
            terms: vec![
                term(0.06 * 0.1f64.cos(), [0, 0, 0]),
                term(-0.008, [1, 0, 0]),
                term(-0.006, [0, 1, 0]),
                term(0.001, [0, 2, 1]),
                term(-0.002, [0, 0, 2]),
            ],
        },
    )
}

/// Every code path the redundant transcription takes: min_effort and min_jerk on the net
/// torques and the motion, both muscle terms (exponent 3, muscle weights), reserves and the
/// polynomial muscle.
fn everything(intervals: usize) -> MuscleDrivenProblem {
    let mut p = index_finger_muscle_problem(MuscleQuantity::Excitation, intervals);
    let tip = p.base.target.first_point().cloned();
    for (w, name) in [(0.3, "min_effort"), (1e-3, "min_jerk")] {
        p.base
            .criterion
            .terms
            .push((w, criterion_by_name(name, tip.as_ref()).unwrap()));
    }
    p.muscle_terms.push(MuscleTerm {
        quantity: MuscleQuantity::Activation,
        weight: 2.0,
        exponent: 3.0,
        muscle_weights: vec![1.0, 2.0, 0.5, 1.0, 3.0, 1.0, 1.0],
    });
    p.reserves = Some(Reserves {
        bound: 0.5,
        weight: 100.0,
    });
    p.muscles.muscles.push(polynomial_muscle());
    p
}

#[test]
fn redundant_derivatives_are_exact_at_random_points() {
    let p = everything(4);
    let (it, s) = default_start(&p);
    let nlp = MuscleDrivenNlp::with_transcription(p, &it, &s, REDUNDANT).unwrap();
    assert_eq!(nlp.transcription(), REDUNDANT);
    let n = nlp.num_variables();
    let (mut lo, mut hi) = (vec![0.0; n], vec![0.0; n]);
    nlp.variable_bounds(&mut lo, &mut hi);
    let x = perturbed(nlp.start(), 11, &lo, &hi);
    let mut scaled = Scaled::new(nlp);
    assert_exact(&mut scaled, &x, 1e-5, "muscle-driven NLP");
}

// Ipopt's second-order checker on this NLP (231 variables) takes about 2 min of CPU, beyond
// the CI budget: run it with `cargo test --release --test muscle_redundant -- --ignored`.
// The central-difference check above runs in CI.
#[test]
#[ignore = "about 2 min of CPU; run with --ignored"]
fn ipopt_derivative_checker_finds_no_error_on_the_redundant_transcription() {
    let p = everything(4);
    let dir = std::env::temp_dir().join(format!("dmocc_muscle_red_dc_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("ipopt.out");
    let settings = Settings {
        max_iter: 0,
        derivative_test: Some(dmocc::ipopt::DerivativeTest::SecondOrder),
        ..Settings::default()
    }
    .with_option("output_file", file.display().to_string().as_str())
    .with_option("file_print_level", 5)
    .with_option("derivative_test_perturbation", 1e-7)
    .with_option("derivative_test_tol", 1e-4)
    .with_option("point_perturbation_radius", 0.0);
    let _ = solve_muscle_driven_with(&p, None, &settings, REDUNDANT, &mut |_| true).unwrap();
    let out = std::fs::read_to_string(&file).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert!(
        out.contains("Starting derivative checker"),
        "the checker ran"
    );
    assert!(
        out.contains("No errors detected by derivative checker"),
        "{}",
        out.lines()
            .filter(|l| l.contains('*'))
            .take(20)
            .collect::<Vec<_>>()
            .join("\n")
    );
}

fn solve(p: &MuscleDrivenProblem, kind: TranscriptionKind) -> MuscleSolution {
    let settings = SolveOptions::default().settings;
    let sol = solve_muscle_driven_with(p, None, &settings, kind, &mut |_| true).unwrap();
    let t = &sol.solution.callback_times;
    println!(
        "{} on {kind:?}: {:?} J = {:.12e}, {} iterations, {:.3} s (callbacks: f+g {:.3} s, jac {:.3} s, hess {:.3} s), residuals {:?}",
        p.criterion_name(),
        sol.solution.status,
        sol.solution.objective,
        sol.solution.iterations,
        sol.solution.solve_seconds,
        (t.f.total + t.grad_f.total + t.g.total).as_secs_f64(),
        t.jac_g.total.as_secs_f64(),
        t.h.total.as_secs_f64(),
        sol.residuals
    );
    sol
}

/// Both transcriptions: Solve_Succeeded, every row group's residual small, the same
/// objective to 1e-6 relative and the same joint trajectories to 1e-6 rad.
fn assert_same_optimum(p: &MuscleDrivenProblem) {
    let reduced = solve(p, REDUCED);
    let redundant = solve(p, REDUNDANT);
    for sol in [&reduced, &redundant] {
        assert_eq!(sol.solution.status, Status::Succeeded);
        for (group, worst) in &sol.residuals {
            assert!(*worst <= 1e-8, "{group}: {worst:e}");
        }
    }
    assert!(
        redundant.residuals.iter().any(|(g, _)| g == "holonomic"),
        "the redundant rows are reported"
    );
    let (a, b) = (reduced.solution.objective, redundant.solution.objective);
    let rel = ((a - b) / a).abs();
    let worst = reduced
        .solution
        .trajectory
        .u
        .iter()
        .zip(&redundant.solution.trajectory.u)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(s, t)| (s - t).abs()))
        .fold(0.0f64, f64::max);
    let worst_a = reduced
        .state
        .a
        .iter()
        .zip(&redundant.state.a)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(s, t)| (s - t).abs()))
        .fold(0.0f64, f64::max);
    println!(
        "{}: objectives differ by {rel:.2e} relative, joint angles by {worst:.2e} rad, activations by {worst_a:.2e}",
        p.criterion_name()
    );
    assert!(rel < 1e-6, "objectives {a:e} and {b:e}");
    assert!(worst < 1e-6, "joint angles differ by {worst:e} rad");
}

#[test]
fn both_transcriptions_give_the_same_muscle_driven_optimum() {
    for q in [MuscleQuantity::Excitation, MuscleQuantity::Activation] {
        assert_same_optimum(&index_finger_muscle_problem(q, 20));
    }
}

#[test]
fn both_transcriptions_agree_with_a_polynomial_muscle_path() {
    let mut p = index_finger_muscle_problem(MuscleQuantity::Excitation, 20);
    p.muscles.muscles.push(polynomial_muscle());
    assert_same_optimum(&p);
}

fn refusal(p: &MuscleDrivenProblem) -> String {
    let (it, s) = default_start(p);
    match MuscleDrivenNlp::with_transcription(p.clone(), &it, &s, REDUNDANT) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_redundant_transcription_refuses_what_it_cannot_read_back() {
    let mut p = index_finger_muscle_problem(MuscleQuantity::Excitation, 4);
    p.base.joint_bounds[1] = (0.0, 4.0);
    let e = refusal(&p);
    assert!(
        e.contains("the redundant transcription") && e.contains("pip") && e.contains("(-pi, pi)"),
        "{e}"
    );
    let mut p = index_finger_muscle_problem(MuscleQuantity::Excitation, 4);
    let tip = p.base.target.first_point().cloned();
    p.base.criterion.terms = vec![(
        1.0,
        criterion_by_name("min_kinetic_energy", tip.as_ref()).unwrap(),
    )];
    let e = refusal(&p);
    assert!(
        e.contains("the redundant transcription evaluates") && e.contains("min_kinetic_energy"),
        "{e}"
    );
}
