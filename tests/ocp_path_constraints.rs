//! Workspace constraints as path inequalities: a body point kept in a half-space or a box
//! at every node, with exact derivatives, active where the free optimum leaves the region.
use dmocc::ipopt::{check_derivatives, CheckSettings, Problem, Scaled, Status};
use dmocc::ocp::checks::residuals;
use dmocc::ocp::index_finger::{finger_tip_point, index_finger_problem};
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::solve::{solve, SolveOptions};
use dmocc::ocp::{PathConstraint, Transcription};
use nalgebra::Vector3;

/// The fingertip may not move back past y = 0.04 m (behind the target's y = 0.049 m).
fn tip_in_front(lower: f64) -> PathConstraint {
    PathConstraint {
        point: finger_tip_point(),
        direction: Vector3::y(),
        lower,
        upper: f64::INFINITY,
    }
}

#[test]
fn path_constraints_have_exact_derivatives() {
    let mut p = index_finger_problem("min_effort", 8).unwrap();
    p.path_constraints.push(tip_in_front(0.04));
    // A box on the medial phalanx's distal end (the DIP joint), z only.
    let dip = dmocc::mechanics::BodyPoint::new(&p.system, 1, &Vector3::new(0.0, 0.0272, 0.0));
    p.path_constraints.push(PathConstraint {
        point: dip,
        direction: Vector3::z(),
        lower: -0.01,
        upper: 0.06,
    });
    let guess = default_guess(&p);
    let mut nlp = Scaled::new(Transcription::new(p, &guess).unwrap());
    let mut x = vec![0.0; nlp.num_variables()];
    nlp.initial_point(&mut x);
    x.iter_mut()
        .enumerate()
        .for_each(|(i, v)| *v += 0.01 * ((i * 37 % 11) as f64 - 5.0) / 5.0);
    let m = nlp.num_constraints();
    let lambda: Vec<f64> = (0..m).map(|i| ((i * 13 % 9) as f64 - 4.0) / 4.0).collect();
    let settings = CheckSettings {
        step: 1e-6,
        tolerance: 1e-5,
        ..CheckSettings::default()
    };
    let report = check_derivatives(&mut nlp, &x, &lambda, 0.7, &settings).unwrap();
    println!("{report}");
    assert!(report.is_ok() && report.missing.is_empty());
}

#[test]
fn a_half_space_keeps_min_effort_in_front_and_costs_effort() {
    let options = SolveOptions {
        starts: 4,
        ..SolveOptions::default()
    };
    let free = index_finger_problem("min_effort", 50).unwrap();
    let a = solve(&free, None, &options, &mut |_, _| true).unwrap();
    let tip = finger_tip_point();
    let min_y = |s: &dmocc::ocp::solve::OcpSolution| {
        s.trajectory
            .nodes
            .iter()
            .map(|n| tip.position(n.q.as_slice()).y)
            .fold(f64::INFINITY, f64::min)
    };
    let mut bounded = free.clone();
    bounded.path_constraints.push(tip_in_front(0.04));
    let b = solve(&bounded, None, &options, &mut |_, _| true).unwrap();
    let nlp = Transcription::new(bounded.clone(), &b.trajectory).unwrap();
    let r = residuals(&nlp, &b.trajectory);
    println!(
        "free: J = {:.8e}, tip y down to {:.4} m; with y >= 0.04 m: {} J = {:.8e}, tip y down to {:.6} m; {r:?}",
        a.objective,
        min_y(&a),
        b.status,
        b.objective,
        min_y(&b)
    );
    assert_eq!(b.status, Status::Succeeded);
    assert!(
        min_y(&a) < 0.04,
        "the free optimum must leave the half-space for this test to mean anything"
    );
    assert!(min_y(&b) >= 0.04 - 1e-12);
    assert!(r.path <= 1e-12 && r.del_max <= 1e-9 && r.target <= 1e-8);
    assert!(b.objective >= a.objective * (1.0 - 1e-9));
}

#[test]
fn scenario_files_state_half_spaces_and_boxes() {
    let base = std::fs::read_to_string("scenarios/index_finger.toml").unwrap();
    let text = format!(
        "{base}\n[[path_constraints]]\nbody = \"distal\"\nnormal = [0.0, 2.0, 0.0]\noffset = 0.08\n\n[[path_constraints]]\nbody = \"medial\"\nlower = [-1.0, -1.0, -0.01]\nupper = [1.0, 1.0, 0.06]\n"
    );
    let s = dmocc::scenario::parse(&text, "hand.toml").unwrap();
    let pc = &s.problem.path_constraints;
    assert_eq!(pc.len(), 1 + 3);
    assert_eq!(pc[0].direction, Vector3::y());
    assert!(
        (pc[0].lower - 0.04).abs() < 1e-15,
        "the offset is divided by |normal|"
    );
    assert_eq!((pc[3].lower, pc[3].upper), (-0.01, 0.06));
    let bad =
        format!("{base}\n[[path_constraints]]\nbody = \"distal\"\nnormal = [0.0, 0.0, 1.0]\n");
    let e = dmocc::scenario::parse(&bad, "hand.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("hand.toml") && e.contains("path_constraints[0]"),
        "{e}"
    );
}
