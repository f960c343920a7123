//! The per-step bound on every body's rotation, tr(R_b(q_n)^T R_b(q_{n+1})) >= 1 + 2 cos
//! Delta: its rows are in both transcriptions of a spherical-shoulder double pendulum, with
//! exact first and second derivatives (Ipopt layer's checker against central differences on
//! the scaled NLP), and they hold at the optimum.
use dmocc::ipopt::{check_derivatives, CheckSettings, Problem, Scaled};
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::redundant::RedundantTranscription;
use dmocc::ocp::rotation_steps::{rotating_bodies, trace, trace_lower_bound};
use dmocc::ocp::solve::{solve, SolveOptions, TranscriptionKind};
use dmocc::ocp::Transcription;
use dmocc::scenario;

/// Two rods on a spherical shoulder and a revolute elbow; the lower rod's end reaches a
/// point, rest to rest, minimum effort.
fn spherical_arm(intervals: usize) -> scenario::Scenario {
    let text = format!(
        r#"
name = "spherical_arm"
gravity = [0.0, 0.0, -9.81]
[[bodies]]
name = "upper"
shape = {{ type = "cylinder", length = 0.5, radius = 0.02 }}
mass = 1.0
[[bodies]]
name = "lower"
shape = {{ type = "cylinder", length = 0.5, radius = 0.02 }}
mass = 1.0
[[joints]]
name = "shoulder"
type = "spherical"
parent = "base"
child = "upper"
initial_deg = [-90.0, 0.0, 0.0]
[[joints]]
name = "elbow"
type = "revolute"
parent = "upper"
child = "lower"
axis = [1.0, 0.0, 0.0]
initial_deg = 0.0
[time]
duration = 1.0
intervals = {intervals}
[target]
body = "lower"
position = [0.3, 0.4, -0.5]
[criterion]
name = "min_effort"
"#
    );
    scenario::parse(&text, "spherical_arm.toml").unwrap()
}

fn perturbed<P: Problem>(nlp: &P, amplitude: f64, seed: u64) -> Vec<f64> {
    let mut x = vec![0.0; nlp.num_variables()];
    nlp.initial_point(&mut x);
    let mut s = seed | 1;
    for v in x.iter_mut() {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        *v += amplitude * ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
    }
    x
}

fn check<P: Problem>(nlp: &mut Scaled<P>, amplitude: f64, label: &str) {
    let x = perturbed(&nlp.inner, amplitude, 29);
    let m = nlp.num_constraints();
    let lambda: Vec<f64> = (0..m).map(|i| ((i * 37 % 11) as f64 - 5.0) / 5.0).collect();
    let settings = CheckSettings {
        step: 1e-6,
        tolerance: 1e-5,
        ..CheckSettings::default()
    };
    let report = check_derivatives(nlp, &x, &lambda, 0.7, &settings).unwrap();
    println!("{label}: {report}");
    assert!(
        report.is_ok() && report.missing.is_empty(),
        "{label}: {report}"
    );
}

#[test]
fn rotation_rows_have_exact_derivatives_in_both_transcriptions() {
    let s = spherical_arm(6);
    let p = &s.problem;
    assert_eq!(rotating_bodies(&p.system), vec![0, 1]);
    let guess = default_guess(p);
    let reduced = Transcription::new(p.clone(), &guess).unwrap();
    let groups = reduced.row_groups();
    let rotation = groups.iter().find(|g| g.2 == "rotation_step").unwrap();
    assert_eq!(rotation.1, 6 * 2, "one row per step and body");
    let d = reduced.variable_scaling();
    check(&mut Scaled::with_variables(reduced, d), 0.3, "reduced");
    let redundant = RedundantTranscription::new(p.clone(), &guess).unwrap();
    check(&mut Scaled::new(redundant), 0.02, "redundant");
}

/// With the default 30 deg bound no body turns more than 30 deg in a step, in either
/// transcription, at a first-order point in physical units. (Their optima differ here: the
/// redundant transcription's controls at a spherical joint are body torques of the
/// director-built null space, the reduced one's are conjugate to the rotation vector, so
/// min_effort weighs other quantities.)
#[test]
fn the_bound_holds_at_the_optimum_in_both_transcriptions() {
    let s = spherical_arm(30);
    let bound = s.problem.max_step.expect("the default bound");
    for kind in [TranscriptionKind::Reduced, TranscriptionKind::Redundant] {
        let options = SolveOptions {
            transcription: kind,
            ..s.options.clone()
        };
        let sol = solve(&s.problem, None, &options, &mut |_, _| true).unwrap();
        assert!(sol.status.is_success(), "{kind:?}: {}", sol.status);
        let nodes = &sol.trajectory.nodes;
        let worst = nodes
            .windows(2)
            .flat_map(|w| (0..2).map(move |b| trace(w[0].q.as_slice(), w[1].q.as_slice(), b)))
            .fold(f64::INFINITY, f64::min);
        println!(
            "{kind:?}: J = {:.10e}, smallest trace {worst:.6} (bound {:.6}), {:?}",
            sol.objective,
            trace_lower_bound(bound),
            sol.kkt
        );
        assert!(worst >= trace_lower_bound(bound) - 1e-9);
        assert!(sol.kkt.passed, "{kind:?}: {:?}", sol.kkt);
        assert!(
            sol.quality.step_bound_active > 0,
            "{kind:?}: a 1 s reach needs the bound"
        );
    }
}
