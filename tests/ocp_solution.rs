//! The solution object reports the time grid, coordinates, controls, momenta, energies,
//! point paths and orientations for both transcriptions: a redundant solution with rest
//! imposed at both ends reports |pi_0|, |pi_N| at round-off (its controls act through the
//! director-built null space; read as joint torques they give a wrong pi_0), and the two
//! transcriptions of one problem report the same momenta and energies.
use dmocc::ipopt::Status;
use dmocc::mechanics::ReducedDynamics;
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::solve::{OcpSolution, SolveOptions, TranscriptionKind};
use dmocc::ocp::OptimalControlProblem;
use std::path::Path;

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn largest_difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs()))
        .fold(0.0, f64::max)
}

fn solve(problem: &OptimalControlProblem, kind: TranscriptionKind) -> OcpSolution {
    let options = SolveOptions {
        transcription: kind,
        ..SolveOptions::default()
    };
    let s = problem.solve(&options).unwrap();
    assert_eq!(s.status, Status::Succeeded, "{kind:?}");
    assert_eq!(s.transcription, kind);
    s
}

/// Kinetic energy 1/2 pi^T (DF^T M DF)^{-1} pi at an end node, from the momentum.
fn kinetic_from_momentum(problem: &OptimalControlProblem, s: &OcpSolution, n: usize) -> f64 {
    let pi = &s.momenta(problem)[n];
    let e = problem.system.discrete_energy(&s.trajectory.u[n], pi);
    e - problem.system.potential(s.trajectory.nodes[n].q.as_slice())
        - problem.system.spring_energy(&s.trajectory.u[n])
}

#[test]
fn a_redundant_solution_at_rest_reports_zero_end_momenta() {
    // The free box of scenarios/free_body_reorientation.toml (body torques through the
    // director null space; B_n != I for its rotation-vector coordinates), on N = 20.
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/free_body_reorientation.toml");
    let mut scenario = dmocc::scenario::load(&file).unwrap();
    scenario.problem.intervals = 20;
    let problem = &scenario.problem;
    assert_eq!(scenario.options.transcription, TranscriptionKind::Redundant);
    let s = solve(problem, TranscriptionKind::Redundant);
    let pi = s.momenta(problem);
    let n = problem.intervals;
    let (p0, pn) = (norm(&pi[0]), norm(&pi[n]));
    println!("redundant: |pi_0| = {p0:.2e}, |pi_N| = {pn:.2e}");
    assert!(p0 < 1e-9 && pn < 1e-9, "{p0:e} {pn:e}");
    // The controls read as joint torques (the reduced formula) do not give rest: the test
    // sees the difference.
    let wrong = s.trajectory.momenta(&ReducedDynamics::new(&problem.system));
    println!(
        "read as joint torques: |pi_0| = {:.2e}, |pi_N| = {:.2e}",
        norm(&wrong[0]),
        norm(&wrong[n])
    );
    assert!(norm(&wrong[0]).max(norm(&wrong[n])) > 1e-6);
    // The solution file reports the same momenta, and zero kinetic energy at both ends.
    let residuals =
        dmocc::ocp::checks::residuals_in(problem, s.transcription, &s.trajectory).unwrap();
    let f = dmocc::report::SolutionFile::new("box", problem, &s, &scenario.dof_names, residuals);
    assert_eq!(f.momentum, pi);
    assert!(f.kinetic_energy[0].abs() < 1e-15 && f.kinetic_energy[n].abs() < 1e-15);
    // The report: the grid, the energies (T + V = E, rest at both ends, no gravity, so
    // E_N - E_0 = W_N is the balance), the orientation reaching the target.
    let r = s.report(problem);
    assert_eq!(r.t.len(), n + 1);
    assert_eq!(r.t[n], problem.duration);
    let e = &r.energies;
    for k in 0..=n {
        assert_eq!(e.kinetic[k] + e.potential[k], e.total[k]);
    }
    assert!(e.kinetic[0].abs() < 1e-12 && e.kinetic[n].abs() < 1e-12);
    assert!(e.total.iter().all(|x| x.is_finite()) && e.work[0] == 0.0);
    let dmocc::ocp::Target::Orientation { body, rotation } = &problem.target else {
        panic!("an orientation target")
    };
    let last = r.orientations[n][*body];
    assert!((last - rotation).abs().max() < 1e-8, "{last} {rotation}");
    let first = r.orientations[0][*body];
    assert!((first - nalgebra::Matrix3::identity()).abs().max() < 1e-15);
}

#[test]
fn both_transcriptions_report_the_same_momenta_and_energies() {
    let problem = index_finger_problem("min_torque_change", 20).unwrap();
    let reduced = solve(&problem, TranscriptionKind::Reduced);
    let redundant = solve(&problem, TranscriptionKind::Redundant);
    let (a, b) = (reduced.report(&problem), redundant.report(&problem));
    let n = problem.intervals;
    assert_eq!(a.t, b.t);
    let du = largest_difference(&a.u, &b.u);
    let dpi = largest_difference(&a.momenta, &b.momenta);
    let scale = a.momenta.iter().map(|p| norm(p)).fold(0.0, f64::max);
    let ea = [
        a.energies.kinetic.clone(),
        a.energies.potential.clone(),
        a.energies.total.clone(),
        a.energies.work.clone(),
    ];
    let eb = [
        b.energies.kinetic.clone(),
        b.energies.potential.clone(),
        b.energies.total.clone(),
        b.energies.work.clone(),
    ];
    let de = largest_difference(&ea, &eb);
    let e_scale = a
        .energies
        .kinetic
        .iter()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    println!(
        "reduced vs redundant: u {du:.2e} rad, momenta {dpi:.2e} of {scale:.2e} N m s, energies {de:.2e} of {e_scale:.2e} J"
    );
    assert!(du < 1e-6, "{du:e}");
    assert!(dpi < 1e-6 * scale, "{dpi:e}");
    assert!(de < 1e-6 * e_scale, "{de:e}");
    for s in [&reduced, &redundant] {
        let pi = s.momenta(&problem);
        assert!(norm(&pi[0]) < 1e-9 && norm(&pi[n]) < 1e-9);
        // The end kinetic energies follow from the momenta.
        let r = s.report(&problem);
        for k in [0, n] {
            let t = kinetic_from_momentum(&problem, s, k);
            assert!((t - r.energies.kinetic[k]).abs() < 1e-15 + 1e-9 * e_scale);
        }
        // The target point's path ends at the target.
        let (_, target) = problem.target.points()[0];
        let end = r.target_paths[0][n];
        assert!((end - target).norm() < 1e-8);
        assert_eq!(r.orientations.len(), n + 1);
        assert_eq!(r.orientations[0].len(), 3);
    }
}
