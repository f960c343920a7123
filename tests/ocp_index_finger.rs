//! The CI comparison of the four criteria on the canonical index finger
//! (`docs/index_finger.md`): every criterion converges from the default
//! guess, its optimum is a true discrete trajectory that meets every constraint, each
//! criterion is lowest on its own solution, and the optima converge under refinement.
use dmocc::ipopt::Status;
use dmocc::mechanics::{simulate, NewtonSettings, ReducedDynamics};
use dmocc::ocp::checks::residuals;
use dmocc::ocp::index_finger::{index_finger_problem, FINGER_TARGET};
use dmocc::ocp::solve::{evaluate_criteria, solve, OcpSolution, SolveOptions};
use dmocc::ocp::{OptimalControlProblem, Transcription, PAPER_CRITERIA};
use std::collections::BTreeMap;

fn solved(name: &str, n: usize) -> (OptimalControlProblem, OcpSolution) {
    let p = index_finger_problem(name, n).unwrap();
    let s = solve(&p, None, &SolveOptions::default(), &mut |_, _| true).unwrap();
    (p, s)
}

#[test]
fn every_criterion_converges_to_a_feasible_discrete_trajectory() {
    let mut table: BTreeMap<String, Vec<(String, f64)>> = BTreeMap::new();
    for name in PAPER_CRITERIA {
        let (p, s) = solved(name, 50);
        println!(
            "{name}: {} objective {:.10e} in {} iterations, {:.3} s",
            s.status, s.objective, s.iterations, s.solve_seconds
        );
        assert_eq!(s.status, Status::Succeeded, "{name}");
        assert!(
            s.iterations >= 5 && s.iterations <= 1000,
            "{name}: {} iterations",
            s.iterations
        );
        let nlp = Transcription::new(p.clone(), &s.trajectory).unwrap();
        let r = residuals(&nlp, &s.trajectory);
        println!("  {r:?}");
        assert!(r.del_max <= 1e-9, "{name}: DEL residual {:e}", r.del_max);
        assert!(
            r.initial_momentum <= 1e-9 && r.final_momentum <= 1e-9,
            "{name}: {r:?}"
        );
        assert!(
            r.target <= 1e-8,
            "{name}: fingertip {:e} m from the target",
            r.target
        );
        assert_eq!(r.bound_violation, 0.0, "{name}: bounds broken");
        assert!(r.holonomic <= 1e-13, "{name}: g(q) = {:e}", r.holonomic);
        let tip = dmocc::ocp::index_finger::finger_tip_point()
            .position(s.trajectory.nodes[50].q.as_slice());
        assert!((tip - nalgebra::Vector3::from(FINGER_TARGET)).norm() <= 1e-8);
        table.insert(
            name.to_string(),
            evaluate_criteria(&p, &s.trajectory, &PAPER_CRITERIA),
        );
        assert!(
            (table[name].iter().find(|(n, _)| n == name).unwrap().1 - s.objective).abs()
                <= 1e-12 * s.objective.abs()
        );
    }
    // The cross table's diagonal property: criterion c is lowest on c's own solution.
    for c in PAPER_CRITERIA {
        let own = table[c].iter().find(|(n, _)| n == c).unwrap().1;
        for other in PAPER_CRITERIA {
            let v = table[other].iter().find(|(n, _)| n == c).unwrap().1;
            println!("{c} on the {other} solution: {v:.6e}");
            assert!(
                own <= v * (1.0 + 1e-9),
                "{c}: own {own:e} > {v:e} on {other}"
            );
        }
    }
}

/// Simulating the optimal torques from any node, with the solution's momentum there,
/// reproduces the following nodes: the optimum is a true discrete trajectory. Windows of
/// ten steps: the open-loop finger is unstable (the curled distal phalanx is an inverted
/// pendulum, growth rate about sqrt(m g c / J) = 32/s, a factor 1.9 per step), so a
/// simulation over all 50 steps amplifies the rounding of the solution by about 1e14.
/// min_effort is checked at N = 100: at N = 50 its first step turns the DIP joint by
/// 70 deg, and the implicit midpoint step from rest then has a second root (DIP 58.6 deg)
/// that Newton's method finds first; both satisfy pi_0 = 0 to rounding.
#[test]
fn optimal_torques_reproduce_the_trajectory_step_by_step() {
    let window = 10;
    for name in PAPER_CRITERIA {
        let intervals = if name == "min_effort" { 100 } else { 50 };
        let (p, s) = solved(name, intervals);
        let it = &s.trajectory;
        let momenta = it.momenta(&ReducedDynamics::new(&p.system));
        let mut worst = 0.0f64;
        for (n, pi) in momenta.iter().enumerate().take(intervals) {
            let end = (n + window).min(intervals);
            let sim = simulate(
                &p.system,
                it.dt,
                &it.u[n],
                pi,
                &it.tau[n..end],
                &NewtonSettings::default(),
            )
            .unwrap();
            for (k, u) in sim.u.iter().enumerate() {
                for (a, b) in u.iter().zip(&it.u[n + k]) {
                    worst = worst.max((a - b).abs());
                }
            }
        }
        println!("{name}: max deviation over {window}-step windows {worst:.2e} rad");
        // tol = 1e-8 on the scaled rows leaves DEL residuals of up to about 5e-15 N m s
        // (min_jerk), which ten steps of the forward Newton replay amplify to about
        // 5e-8 rad; the quality section calls 1e-6 rad under-resolved.
        assert!(worst <= 1e-7, "{name}: {worst:e}");
    }
    // The deviation is the NLP's tolerance, not the transcription: at tol = 1e-11 the
    // min_jerk torques reproduce its trajectory to round-off.
    let p = index_finger_problem("min_jerk", 50).unwrap();
    let mut tight = SolveOptions::default();
    tight.settings.tol = 1e-11;
    let s = solve(&p, None, &tight, &mut |_, _| true).unwrap();
    let momenta = s.trajectory.momenta(&ReducedDynamics::new(&p.system));
    let sim = simulate(
        &p.system,
        s.trajectory.dt,
        &s.trajectory.u[0],
        &momenta[0],
        &s.trajectory.tau[..window],
        &NewtonSettings::default(),
    )
    .unwrap();
    let worst = sim
        .u
        .iter()
        .zip(&s.trajectory.u)
        .flat_map(|(a, b)| a.iter().zip(b.iter()).map(|(x, y)| (x - y).abs()))
        .fold(0.0f64, f64::max);
    println!("min_jerk at tol 1e-11: deviation over the first {window} steps {worst:.2e} rad");
    assert!(worst <= 1e-10, "{worst:e}");
}

/// Doubling N changes the optima of effort, torque change and kinetic energy by a few per
/// cent. The rest-node jerk sums N+2 third differences, so its discrete optimum is that of
/// a movement of duration (N+2) dt: J_N (1 + 2/N)^5 converges to the continuous
/// Flash-Hogan value 720 D^2 / T^5 of a straight rest-to-rest path of length D.
#[test]
fn optima_converge_under_refinement() {
    for name in PAPER_CRITERIA {
        let (_, a) = solved(name, 50);
        let (_, b) = solved(name, 100);
        assert_eq!(b.status, Status::Succeeded, "{name} at N = 100");
        let change = (b.objective - a.objective) / a.objective;
        println!(
            "{name}: N=50 {:.8e}, N=100 {:.8e}, relative change {:+.3}%",
            a.objective,
            b.objective,
            100.0 * change
        );
        if name == "min_jerk" {
            let d = (0.0922f64 - FINGER_TARGET[1]).hypot(FINGER_TARGET[2]);
            let continuous = 720.0 * d * d;
            let a5 = a.objective * 1.04f64.powi(5);
            let b5 = b.objective * 1.02f64.powi(5);
            println!("  J (1+2/N)^5: {a5:.6} (N=50), {b5:.6} (N=100), continuous {continuous:.6}");
            assert!(((b5 - continuous) / continuous).abs() < 2e-3);
            assert!(((a5 - b5) / b5).abs() < 2e-3);
        } else {
            assert!(change.abs() < 0.05, "{name}: {change}");
        }
    }
}

/// min_effort has several local optima; the multi-start finds one at least as good as the
/// default start's and says how many starts reached it.
#[test]
fn multi_start_reports_the_best_min_effort_optimum() {
    let p = index_finger_problem("min_effort", 50).unwrap();
    let one = solve(&p, None, &SolveOptions::default(), &mut |_, _| true).unwrap();
    let options = SolveOptions {
        starts: 8,
        ..SolveOptions::default()
    };
    let many = solve(&p, None, &options, &mut |_, _| true).unwrap();
    println!(
        "one start {:.10e}; eight starts {:.10e} ({:?})",
        one.objective, many.objective, many.starts
    );
    assert_eq!(many.status, Status::Succeeded);
    assert_eq!(many.starts.tried, 8);
    assert!(many.objective <= one.objective * (1.0 + 1e-9));
    assert!(many.starts.reached_best >= 1 && many.starts.reached_best <= many.starts.converged);
    let best = many.starts.objectives[many.starts.best];
    assert_eq!(best, many.objective);
}
