//! min_jerk with its third differences lifted into variables (`dmocc::ocp::lifted_jerk`):
//! exact derivatives, the same optimum as the direct formulation, and convergence to
//! tolerances where the direct formulation's rounding floor stops Ipopt.
mod derivative_common;
use derivative_common::{assert_exact, perturbed_start};
use dmocc::ipopt::{Scaled, Solver, Status};
use dmocc::ocp::criteria::{Context, CostTerm, MinJerk};
use dmocc::ocp::index_finger::{finger_tip_point, index_finger_problem, FINGER_TARGET};
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::lifted_jerk::LiftedJerk;
use dmocc::ocp::solve::{solve_from, SolveOptions};
use dmocc::ocp::{OptimalControlProblem, Transcription};

fn check(p: OptimalControlProblem, label: &str, seed: u64) {
    let guess = default_guess(&p);
    let mut nlp = Scaled::new(LiftedJerk::new(p, &guess).unwrap());
    let x = perturbed_start(&nlp, 0.3, 0.05, seed);
    assert_exact(&mut nlp, &x, 1e-5, label);
}

#[test]
fn lifted_jerk_has_exact_derivatives() {
    check(index_finger_problem("min_jerk", 10).unwrap(), "min_jerk", 7);
    let mut p = index_finger_problem("min_jerk", 8).unwrap();
    p.initial.free = true;
    p.initial.u = vec![0.1, 0.2, 0.1];
    check(p, "min_jerk, u_0 free", 9);
}

/// The lifted and the direct formulation at N = 50 reach the same objective (the direct
/// one from the plain reduced transcription, the lifted one through `solve_from`), the
/// lifted one in a fraction of the direct one's iterations at N = 100, and the
/// lifted one also converges at tol = 1e-12 (the direct one reaches max_iter there).
#[test]
fn lifted_jerk_has_the_direct_optimum_and_converges_at_tight_tolerance() {
    let p = index_finger_problem("min_jerk", 50).unwrap();
    let guess = default_guess(&p);
    let settings = SolveOptions::default().settings;
    let mut direct = Transcription::new(p.clone(), &guess).unwrap();
    let d = Solver::new(settings.clone()).solve(&mut direct).unwrap();
    assert_eq!(d.status, Status::Succeeded);
    let ctx_dyn = dmocc::mechanics::ReducedDynamics::new(&p.system);
    let ctx = Context {
        system: &p.system,
        dynamics: &ctx_dyn,
    };
    let jd = MinJerk::with_rest_nodes(finger_tip_point()).value(&ctx, &direct.iterate(&d.x));
    let lifted = solve_from(&p, &guess, &settings, &mut |_| true).unwrap();
    println!(
        "direct J = {jd:.12e} in {} iterations, lifted J = {:.12e} in {}",
        d.iterations, lifted.objective, lifted.iterations
    );
    assert_eq!(lifted.status, Status::Succeeded);
    assert!((lifted.objective - jd).abs() < 1e-8 * jd);
    // On the finer grid N = 100 the direct form needs several times the iterations.
    let p100 = index_finger_problem("min_jerk", 100).unwrap();
    let guess100 = default_guess(&p100);
    let mut direct100 = Transcription::new(p100.clone(), &guess100).unwrap();
    let d100 = Solver::new(settings.clone()).solve(&mut direct100).unwrap();
    let lifted100 = solve_from(&p100, &guess100, &settings, &mut |_| true).unwrap();
    println!(
        "N = 100: direct {} in {} iterations, lifted {} in {}",
        d100.status, d100.iterations, lifted100.status, lifted100.iterations
    );
    assert_eq!(lifted100.status, Status::Succeeded);
    assert!(3 * lifted100.iterations < d100.iterations);
    let mut tight = settings.clone();
    tight.tol = 1e-12;
    let t = solve_from(&p, &guess, &tight, &mut |_| true).unwrap();
    println!(
        "tol 1e-12: {} J = {:.12e} in {} iterations",
        t.status, t.objective, t.iterations
    );
    assert_eq!(t.status, Status::Succeeded);
    assert!((t.objective - jd).abs() < 1e-8 * jd);
    // The solution is a trajectory of the problem: DEL, momenta and target hold.
    let nlp = Transcription::new(p.clone(), &t.trajectory).unwrap();
    let r = dmocc::ocp::checks::residuals(&nlp, &t.trajectory);
    println!("{r:?}");
    assert!(r.del_max < 1e-9 && r.initial_momentum < 1e-9 && r.final_momentum < 1e-9);
    assert!(r.target < 1e-8 && r.bound_violation == 0.0);
    // The rest-node formula: J_N (1 + 2/N)^5 against Flash and Hogan's 720 D^2 / T^5.
    let x0 = finger_tip_point().position(&p.system.configuration_of(&[0.0; 3]));
    let dist = (nalgebra::Vector3::from(FINGER_TARGET) - x0).norm();
    let rel = t.objective * (1.0 + 2.0 / 50.0f64).powi(5) / (720.0 * dist * dist) - 1.0;
    println!("J_N (1 + 2/N)^5 / (720 D^2/T^5) - 1 = {rel:.3e}");
    assert!(rel.abs() < 3e-3);
}
