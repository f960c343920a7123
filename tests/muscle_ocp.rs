//! The muscle-driven transcription: exact derivatives (central differences and Ipopt's
//! derivative checker), the NLP size, and the optima of min_excitation and min_activation
//! at N = 50 and 100 from the default guess with their residuals.
use dmocc::actuation::{Monomial, MusclePath, MuscleTendonUnit};
mod derivative_common;
use derivative_common::assert_exact;
use dmocc::ipopt::{Problem, Scaled, Settings, Status};
use dmocc::ocp::criteria::criterion_by_name;
use dmocc::ocp::muscle_driven::finger::index_finger_muscle_problem;
use dmocc::ocp::muscle_driven::{
    default_start, solve_muscle_driven, MuscleDrivenNlp, MuscleDrivenProblem, MuscleQuantity,
    MuscleSolution, MuscleTerm, Reserves,
};
use dmocc::ocp::solve::SolveOptions;

fn perturbed(x: &[f64], seed: u64, lo: &[f64], hi: &[f64]) -> Vec<f64> {
    let mut s = seed | 1;
    x.iter()
        .enumerate()
        .map(|(i, v)| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let r = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            (v + 0.3 * r * (0.05 + v.abs())).clamp(lo[i].max(-1e3), hi[i].min(1e3))
        })
        .collect()
}

/// A problem that exercises every code path: torque and muscle terms with exponent 3 and
/// muscle weights, reserves, and a seventh muscle with a polynomial path.
fn everything(intervals: usize) -> MuscleDrivenProblem {
    let mut p = index_finger_muscle_problem(MuscleQuantity::Excitation, intervals);
    let tip = p.base.target.first_point().cloned();
    p.base
        .criterion
        .terms
        .push((0.3, criterion_by_name("min_effort", tip.as_ref()).unwrap()));
    p.base
        .criterion
        .terms
        .push((1e-3, criterion_by_name("min_jerk", tip.as_ref()).unwrap()));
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
    p.muscles.muscles.push(MuscleTendonUnit::new(
        "POLY",
        60.0,
        0.06,
        0.1,
        MusclePath::Polynomial {
            terms: vec![
                Monomial {
                    coefficient: 0.06,
                    exponents: vec![0, 0, 0],
                },
                Monomial {
                    coefficient: -0.008,
                    exponents: vec![1, 0, 0],
                },
                Monomial {
                    coefficient: -0.006,
                    exponents: vec![0, 1, 0],
                },
                Monomial {
                    coefficient: 0.001,
                    exponents: vec![0, 2, 1],
                },
            ],
        },
    ));
    p
}

#[test]
fn derivatives_are_exact_at_random_points() {
    let p = everything(8);
    let (it, s) = default_start(&p);
    let nlp = MuscleDrivenNlp::new(p, &it, &s).unwrap();
    let n = nlp.num_variables();
    let (mut lo, mut hi) = (vec![0.0; n], vec![0.0; n]);
    nlp.variable_bounds(&mut lo, &mut hi);
    let x = perturbed(nlp.start(), 7, &lo, &hi);
    let mut scaled = Scaled::new(nlp);
    assert_exact(&mut scaled, &x, 1e-5, "muscle-driven NLP");
}

#[test]
fn ipopt_derivative_checker_finds_no_error() {
    let p = everything(6);
    let dir = std::env::temp_dir().join(format!("dmocc_muscle_dc_{}", std::process::id()));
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
    let _ = solve_muscle_driven(&p, None, &settings, &mut |_| true).unwrap();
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

#[test]
fn nlp_size_is_the_pages_plus_the_torque_variables() {
    let p = index_finger_muscle_problem(MuscleQuantity::Excitation, 50);
    let (it, s) = default_start(&p);
    let nlp = MuscleDrivenNlp::new(p, &it, &s).unwrap();
    // The page: 756 variables, 461 equality rows; plus N d = 150 of each for tau_n.
    assert_eq!(nlp.num_variables(), 756 + 150);
    assert_eq!(nlp.num_constraints(), 461 + 150);
}

fn solve(quantity: MuscleQuantity, intervals: usize) -> MuscleSolution {
    let p = index_finger_muscle_problem(quantity, intervals);
    let settings = SolveOptions::default().settings;
    let sol = solve_muscle_driven(&p, None, &settings, &mut |_| true).unwrap();
    println!(
        "{:?} N = {intervals}: {:?} J = {:.9e}, {} iterations, {:.3} s, residuals {:?}",
        quantity,
        sol.solution.status,
        sol.solution.objective,
        sol.solution.iterations,
        sol.solution.solve_seconds,
        sol.residuals
    );
    sol
}

fn assert_optimum(sol: &MuscleSolution, intervals: usize) {
    assert_eq!(sol.solution.status, Status::Succeeded);
    for (group, worst) in &sol.residuals {
        let tol = if group == "target" { 1e-8 } else { 1e-9 };
        assert!(*worst <= tol, "{group}: {worst:e}");
    }
    assert_eq!(sol.state.a.len(), intervals + 1);
    for (n, an) in sol.state.a.iter().enumerate() {
        for (m, a) in an.iter().enumerate() {
            assert!((0.01..=1.0).contains(a), "a[{n}][{m}] = {a}");
        }
    }
    // The page: both criteria move the DIP joint to its 70 deg limit.
    let dip = sol
        .solution
        .trajectory
        .u
        .iter()
        .map(|u| u[2])
        .fold(0.0f64, f64::max);
    assert!(
        (dip.to_degrees() - 70.0).abs() < 1e-6,
        "DIP reaches {} deg",
        dip.to_degrees()
    );
    for (e0, a0) in sol.state.e[0].iter().zip(&sol.state.a[0]) {
        assert!((e0 - a0).abs() <= 1e-9);
    }
}

#[test]
fn min_excitation_and_min_activation_at_50_and_100() {
    for q in [MuscleQuantity::Excitation, MuscleQuantity::Activation] {
        for n in [50, 100] {
            let sol = solve(q, n);
            assert_optimum(&sol, n);
        }
    }
}
