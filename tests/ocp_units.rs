//! Convergence does not depend on units, size or gravity: the same physical problem in SI,
//! in mm-g-ms, 1000 times heavier and 10 times larger (dynamically similar: times by
//! sqrt(10), so that g L / T^2 is unchanged) is the same scaled NLP, because every scale
//! factor is a magnitude of the problem itself (the torques the start needs, the system's
//! size, the criterion at the start). Each solve succeeds, the motions agree to 1e-6 rad
//! and the objectives stand in the exact ratios dimensional analysis predicts:
//! min_effort = dt sum tau^2 scales as M^2 L^4 T^-3.
use dmocc::ipopt::Status;
use dmocc::ocp::solve::{solve, OcpSolution, SolveOptions};
use dmocc::scenario;

/// A vertical two-link arm lifting its hand, with lengths times `l`, masses times `m`,
/// times times `t` and gravity `g` (in the scaled units).
fn arm(l: f64, m: f64, t: f64, g: f64, criterion: &str) -> String {
    format!(
        r#"
name = "arm"
gravity = [0.0, 0.0, {g:e}]
[[bodies]]
name = "upper"
shape = {{ type = "cylinder", length = {l1:e}, radius = {r1:e} }}
mass = {m1:e}
[[bodies]]
name = "fore"
shape = {{ type = "cylinder", length = {l2:e}, radius = {r2:e} }}
mass = {m2:e}
[[joints]]
name = "shoulder"
type = "revolute"
parent = "base"
child = "upper"
axis = [1.0, 0.0, 0.0]
initial_deg = -60.0
bounds_deg = [-170.0, 170.0]
[[joints]]
name = "elbow"
type = "revolute"
parent = "upper"
child = "fore"
axis = [1.0, 0.0, 0.0]
initial_deg = 30.0
bounds_deg = [0.0, 160.0]
[time]
duration = {dur:e}
intervals = 40
[target]
body = "fore"
position = [0.0, {ty:e}, {tz:e}]
[criterion]
name = "{criterion}"
[solver]
starts = 1
"#,
        l1 = 0.30 * l,
        r1 = 0.04 * l,
        l2 = 0.33 * l,
        r2 = 0.035 * l,
        m1 = 1.59 * m,
        m2 = 1.44 * m,
        dur = 0.8 * t,
        ty = 0.35 * l,
        tz = 0.25 * l,
    )
}

fn solved(text: &str, options: Option<SolveOptions>) -> OcpSolution {
    let s = scenario::parse(text, "arm.toml").unwrap();
    let options = options.unwrap_or(s.options.clone());
    let sol = solve(&s.problem, None, &options, &mut |_, _| true).unwrap();
    println!(
        "{}: J = {:.12e}, {} iterations",
        sol.status, sol.objective, sol.iterations
    );
    sol
}

fn max_angle_difference(a: &OcpSolution, b: &OcpSolution) -> f64 {
    a.trajectory
        .u
        .iter()
        .flatten()
        .zip(b.trajectory.u.iter().flatten())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Mass, length and time exponents of each criterion: min_effort = dt sum tau^2 scales as
/// M^2 L^4 T^-3, min_torque_change = dt sum |dtau/dt|^2 as M^2 L^4 T^-5,
/// min_kinetic_energy = dt sum pi^T Mr^-1 pi / 2 as M L^2 T^-1 and min_jerk =
/// dt sum |j|^2 (solved in the lifted form) as L^2 T^-5.
const CRITERIA: [(&str, [i32; 3]); 4] = [
    ("min_effort", [2, 4, -3]),
    ("min_torque_change", [2, 4, -5]),
    ("min_kinetic_energy", [1, 2, -1]),
    ("min_jerk", [0, 2, -5]),
];

#[test]
fn the_same_arm_in_other_units_sizes_and_masses_is_the_same_solve() {
    let g = -9.81;
    for (criterion, [em, el, et]) in CRITERIA {
        let si = solved(&arm(1.0, 1.0, 1.0, g, criterion), None);
        assert_eq!(si.status, Status::Succeeded, "{criterion}");
        // (length, mass, time) factors of each variant, gravity in its units.
        let variants = [
            ("mm-g-ms", 1e3, 1e3, 1e3),
            ("1000x heavier", 1.0, 1e3, 1.0),
            ("10x larger", 10.0, 1.0, 10f64.sqrt()),
        ];
        for (name, l, m, t) in variants {
            let sol = solved(&arm(l, m, t, g * l / (t * t), criterion), None);
            assert_eq!(sol.status, Status::Succeeded, "{criterion}, {name}");
            let du = max_angle_difference(&si, &sol);
            let predicted = si.objective * m.powi(em) * l.powi(el) * t.powi(et);
            let ratio = sol.objective / predicted;
            println!(
                "{criterion}, {name}: motion differs by {du:.2e} rad, J / predicted = {ratio:.15}"
            );
            assert!(du < 1e-6, "{criterion}, {name}: {du:e} rad");
            assert!(sol.kkt.passed, "{criterion}, {name}: {:?}", sol.kkt);
            assert!(
                (ratio - 1.0).abs() < 1e-8,
                "{criterion}, {name}: ratio {ratio}"
            );
            assert!(
                (sol.iterations as i64 - si.iterations as i64).abs() <= 2,
                "{criterion}, {name}: {} iterations against {}",
                sol.iterations,
                si.iterations
            );
        }
    }
}

/// Without gravity the torque scale comes from the start's inertial torques (not the
/// torque bound): the solve succeeds at the optimum, and tightening tol by 100 changes no
/// objective by more than 1e-6 relative, with gravity or without it.
#[test]
fn tightening_tol_changes_no_objective() {
    for (g, criterion) in [
        (0.0, "min_effort"),
        (0.0, "min_torque_change"),
        (-9.81, "min_torque_change"),
    ] {
        let text = arm(1.0, 1.0, 1.0, g, criterion);
        let s = scenario::parse(&text, "arm.toml").unwrap();
        let a = solved(&text, None);
        let mut tight = s.options.clone();
        tight.settings.tol *= 1e-2;
        let b = solved(&text, Some(tight));
        assert_eq!(a.status, Status::Succeeded, "g = {g} {criterion}");
        let change = (a.objective - b.objective).abs() / b.objective;
        println!("g = {g} {criterion}: relative change {change:.2e}");
        assert!(change < 1e-6, "g = {g} {criterion}: {change:e}");
    }
}

/// The canonical finger with other densities (down to 1e-100 kg/m^3, the torque bound
/// scaled with them, so that it is the same physical problem) or without gravity:
/// Solve_Succeeded at the objective the tighter tol gives, and min_effort in the predicted
/// ratio (rho'/rho)^2 with gravity.
#[test]
fn the_finger_light_heavy_and_weightless() {
    let base = std::fs::read_to_string("scenarios/index_finger.toml").unwrap();
    let one_start = |text: &str, criterion: &str, tol_factor: f64| {
        let mut s = scenario::parse(text, "index_finger.toml").unwrap();
        s.problem.criterion = dmocc::ocp::Criterion::single(
            dmocc::ocp::criterion_by_name(criterion, s.problem.target.first_point()).unwrap(),
        );
        let mut options = s.options.clone();
        options.starts = 1;
        options.settings.tol *= tol_factor;
        solve(&s.problem, None, &options, &mut |_, _| true).unwrap()
    };
    let reference = one_start(&base, "min_effort", 1.0);
    for rho in [1e-10, 1e-100] {
        let b = rho / 1100.0;
        let text = base
            .replace("density = 1100.0", &format!("density = {rho:e}"))
            .replace(
                "torque_bounds = [-1.0, 1.0]",
                &format!("torque_bounds = [{:e}, {b:e}]", -b),
            );
        let sol = one_start(&text, "min_effort", 1.0);
        let ratio = sol.objective / (reference.objective * (rho / 1100.0f64).powi(2));
        println!("density {rho:e}: {} J ratio {ratio:.15}", sol.status);
        assert_eq!(sol.status, Status::Succeeded);
        assert!((ratio - 1.0).abs() < 1e-8, "density {rho:e}: {ratio}");
        assert!(max_angle_difference(&reference, &sol) < 1e-6);
    }
    let weightless = base.replace("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, 0.0, 0.0]");
    for criterion in ["min_effort", "min_torque_change"] {
        let a = one_start(&weightless, criterion, 1.0);
        let b = one_start(&weightless, criterion, 1e-2);
        let change = (a.objective - b.objective).abs() / b.objective;
        println!(
            "no gravity, {criterion}: {} J = {:.10e}, tighter tol changes it by {change:.1e}",
            a.status, a.objective
        );
        assert_eq!(a.status, Status::Succeeded);
        assert!(change < 1e-6, "{criterion}: {change:e}");
    }
}

/// A loose tol lets Ipopt declare success far from the optimum; the first-order check in
/// physical units (the solution's own scales) catches it: the solve is repeated from the
/// point reached, and what is still not a first-order point says so (a warning, not
/// resolved). With the default tol the same arm passes the check at the optimum.
#[test]
fn a_premature_success_is_caught_in_physical_units() {
    let text = arm(1.0, 1.0, 1.0, -9.81, "min_effort");
    let tight = solved(&text, None);
    assert!(tight.kkt.passed, "{:?}", tight.kkt);
    assert!(tight.kkt.stationarity < 1e-6 && tight.kkt.feasibility < 1e-8);
    let mut loose = scenario::parse(&text, "arm.toml").unwrap().options;
    loose.settings.tol = 0.5;
    loose.settings = loose
        .settings
        .with_option("dual_inf_tol", 0.5)
        .with_option("constr_viol_tol", 1e-3)
        .with_option("compl_inf_tol", 0.5);
    let sol = solved(&text, Some(loose));
    let gap = (sol.objective - tight.objective) / tight.objective;
    println!(
        "loose tol: {} after {} iterations ({} re-solves), J {gap:+.2e} relative to the optimum, {:?}",
        sol.status, sol.iterations, sol.scale_check.resolves, sol.kkt
    );
    assert_eq!(sol.status, Status::Succeeded);
    if sol.kkt.passed {
        // Then the re-solves reached the optimum.
        assert!(gap.abs() < 1e-6, "passed {gap:e} above the optimum");
    } else {
        assert!(sol.scale_check.resolves >= 1, "no re-solve");
        assert!(!sol.quality.resolved);
        assert!(sol
            .quality
            .warnings
            .iter()
            .any(|w| w.contains("not a first-order point")));
    }
}

/// Largest |a_i - b_i| relative to the largest |a_i|.
fn relative_gap(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let top = a.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / top
}

/// min_jerk's lifted NLP (`dmocc::ocp::lifted_jerk`, extra variables k_s for the third
/// differences) is the same scaled NLP in mm-g-ms, 1000x heavier and 10x larger: the
/// scaled start, objective, gradient, rows and Jacobian agree to rounding, so Ipopt takes
/// the same steps in every unit system (a scale such as dt^(-5/2) for k would not be).
#[test]
fn the_lifted_jerk_nlp_is_the_same_scaled_nlp_in_every_unit_system() {
    use dmocc::ipopt::{Problem, Scaled};
    use dmocc::ocp::initial_guess::default_guess;
    use dmocc::ocp::lifted_jerk::LiftedJerk;
    let scaled_at_start = |text: &str| {
        let s = scenario::parse(text, "arm.toml").unwrap();
        let guess = default_guess(&s.problem);
        let lifted = LiftedJerk::new(s.problem.clone(), &guess).unwrap();
        let d = lifted.variable_scaling();
        let mut nlp = Scaled::with_variables(lifted, d);
        let n = nlp.num_variables();
        let mut x = vec![0.0; n];
        nlp.initial_point(&mut x);
        let f = nlp.objective(&x, true).unwrap();
        let mut grad = vec![0.0; n];
        assert!(nlp.objective_gradient(&x, false, &mut grad));
        let mut g = vec![0.0; nlp.num_constraints()];
        assert!(nlp.constraints(&x, false, &mut g));
        let mut jac = vec![0.0; nlp.jacobian_structure().len()];
        assert!(nlp.jacobian_values(&x, false, &mut jac));
        (x, f, grad, g, jac)
    };
    let g0 = -9.81;
    let si = scaled_at_start(&arm(1.0, 1.0, 1.0, g0, "min_jerk"));
    for (name, l, m, t) in [
        ("mm-g-ms", 1e3, 1e3, 1e3),
        ("1000x heavier", 1.0, 1e3, 1.0),
        ("10x larger", 10.0, 1.0, 10f64.sqrt()),
    ] {
        let other = scaled_at_start(&arm(l, m, t, g0 * l / (t * t), "min_jerk"));
        let gaps = [
            relative_gap(&si.0, &other.0),
            (si.1 - other.1).abs() / si.1.abs(),
            relative_gap(&si.2, &other.2),
            relative_gap(&si.3, &other.3),
            relative_gap(&si.4, &other.4),
        ];
        println!(
            "{name}: scaled x0, f, grad f, g, jac g differ by {:?}",
            gaps.map(|v| format!("{v:.1e}"))
        );
        for (what, gap) in ["x0", "f", "grad f", "g", "jac g"].iter().zip(gaps) {
            assert!(gap < 1e-9, "{name}: scaled {what} differs by {gap:e}");
        }
    }
}
