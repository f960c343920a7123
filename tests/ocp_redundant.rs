//! The redundant transcription (director coordinates q_n as variables, g(q_n) = 0 at every
//! node, the DEL premultiplied by the director-built null space matrix P(q_n)) against the
//! reduced one on the index finger: exact derivatives, and the same optimum.
use dmocc::ipopt::{check_derivatives, CheckSettings, Problem, Scaled, Solver, Status};
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::redundant::RedundantTranscription;
use dmocc::ocp::solve::{solve, SolveOptions};

#[test]
fn redundant_derivatives_are_exact() {
    for name in ["min_torque_change", "min_jerk"] {
        let p = index_finger_problem(name, 6).unwrap();
        let guess = default_guess(&p);
        let mut nlp = Scaled::new(RedundantTranscription::new(p, &guess).unwrap());
        let mut x = vec![0.0; nlp.num_variables()];
        nlp.initial_point(&mut x);
        let mut s = 17u64;
        for v in x.iter_mut() {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            *v += 0.02 * ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
        }
        let m = nlp.num_constraints();
        let lambda: Vec<f64> = (0..m).map(|i| ((i * 31 % 7) as f64 - 3.0) / 3.0).collect();
        let settings = CheckSettings {
            step: 1e-6,
            tolerance: 1e-5,
            ..CheckSettings::default()
        };
        let report = check_derivatives(&mut nlp, &x, &lambda, 0.9, &settings).unwrap();
        println!("{name}: {report}");
        assert!(
            report.is_ok() && report.missing.is_empty(),
            "{name}: {report}"
        );
    }
}

#[test]
fn both_transcriptions_reach_the_same_optimum() {
    let p = index_finger_problem("min_torque_change", 50).unwrap();
    let reduced = solve(&p, None, &SolveOptions::default(), &mut |_, _| true).unwrap();
    assert_eq!(reduced.status, Status::Succeeded);
    let mut nlp = RedundantTranscription::new(p.clone(), &default_guess(&p)).unwrap();
    let sol = Solver::new(SolveOptions::default().settings)
        .solve(&mut nlp)
        .unwrap();
    let objective = nlp.criterion_value(&sol.x);
    println!(
        "reduced: {} J = {:.12e} ({} iterations, {} variables); redundant: {} J = {:.12e} ({} iterations, {} variables, {:.2} s)",
        reduced.status,
        reduced.objective,
        reduced.iterations,
        6 * 50,
        sol.status,
        objective,
        sol.iterations,
        nlp.num_variables(),
        sol.wall_time.as_secs_f64()
    );
    assert_eq!(sol.status, Status::Succeeded);
    assert!(((objective - reduced.objective) / reduced.objective).abs() < 1e-6);
    let angles = nlp.joint_angles(&sol.x);
    let worst = angles
        .iter()
        .zip(&reduced.trajectory.u)
        .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
        .fold(0.0f64, f64::max);
    println!("largest difference of the joint angles {worst:.2e} rad");
    assert!(worst < 1e-6, "{worst:e}");
}
