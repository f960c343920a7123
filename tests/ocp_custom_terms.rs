//! User-defined cost terms and constraints by automatic differentiation (`ocp::custom`):
//! the NLP's gradient, Jacobian and Hessian of the Lagrangian against central differences
//! and the derivative checker; the Hessian pattern of a node term has only its node's
//! block; the AD form of min_effort reproduces the built-in optimum; a via-point
//! constraint holds at the solution; bad terms are refused with a message.
mod derivative_common;
use derivative_common::perturbed_start;
use dmocc::ipopt::{check_derivatives, CheckSettings, Problem, Scaled, Status};
use dmocc::mechanics::builder::{SystemBuilder, BASE};
use dmocc::mechanics::{BodyPoint, Matter, MultibodySystem, ReducedDynamics, Shape};
use dmocc::nalgebra::Vector3;
use dmocc::ocp::builder::ProblemBuilder;
use dmocc::ocp::criteria::{Context, CostTerm};
use dmocc::ocp::custom::{
    CustomConstraint, CustomCost, NodeConstraint, NodeCost, NodeValues, Reads, Real,
};
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::solve::{SolveOptions, TranscriptionKind};
use dmocc::ocp::variables::{HessianSink, Layout, Var};
use dmocc::ocp::{Criterion, OptimalControlProblem, Transcription};
use std::sync::Arc;

/// The planar two-link arm of scenarios/two_link_arm.toml, with gravity (so that the
/// dynamics rows are nonlinear everywhere).
fn arm() -> (MultibodySystem, BodyPoint) {
    let mut s = SystemBuilder::new([0.0, 0.0, -9.81]);
    let upper = s
        .body(
            "upper_arm",
            Shape::Cylinder {
                length: 0.30,
                radius: 0.04,
            },
            Matter::Mass(1.59),
        )
        .unwrap();
    let fore = s
        .body(
            "forearm",
            Shape::Cylinder {
                length: 0.33,
                radius: 0.035,
            },
            Matter::Mass(1.44),
        )
        .unwrap();
    s.revolute("shoulder", BASE, upper, [1.0, 0.0, 0.0]);
    s.revolute("elbow", upper, fore, [1.0, 0.0, 0.0]);
    let system = s.build().unwrap();
    let hand = BodyPoint::new(&system, 1, &Vector3::new(0.0, 0.33, 0.0));
    (system, hand)
}

/// f = |x(u_n) - c(t_n)|^2 with c a circle arc of radius 0.15 about (0, 0.1, 0.35).
#[derive(Debug)]
struct Tracking(BodyPoint);

fn arc<D: Real>(t: f64) -> [D; 2] {
    let a = 1.5 * t;
    [
        D::from(0.1 + 0.15 * a.cos()),
        D::from(0.35 + 0.15 * a.sin()),
    ]
}

impl NodeCost for Tracking {
    fn name(&self) -> String {
        "tracking".into()
    }
    fn eval<D: Real>(&self, v: &NodeValues<'_, D>) -> D {
        let x = v.point(&self.0);
        let c = arc::<D>(v.time);
        (x[1] - c[0]).powi(2) + (x[2] - c[1]).powi(2)
    }
}

/// f = |x_{n+1} - 2 x_n + x_{n-1}|^2 + sin(u_{n,1}) tau_{n,0} tau_{n+1,1}: a stencil over
/// three nodes and two torques (for the derivative checks only).
#[derive(Debug)]
struct Stencil(BodyPoint);

impl NodeCost for Stencil {
    fn name(&self) -> String {
        "stencil".into()
    }
    fn reads(&self) -> Reads {
        Reads {
            u: Some(-1..=1),
            tau: Some(0..=1),
        }
    }
    fn eval<D: Real>(&self, v: &NodeValues<'_, D>) -> D {
        let a = v.point_at(-1, &self.0);
        let b = v.point(&self.0);
        let c = v.point_at(1, &self.0);
        let acc = c - b * D::from(2.0) + a;
        acc.dot(&acc) + v.u()[1].sin() * v.tau()[0] * v.tau_at(1)[1]
    }
}

/// f = |tau_n|^2: dt sum_n f_n is min_effort.
#[derive(Debug)]
struct Effort;

impl NodeCost for Effort {
    fn name(&self) -> String {
        "effort".into()
    }
    fn reads(&self) -> Reads {
        Reads::torque()
    }
    fn eval<D: Real>(&self, v: &NodeValues<'_, D>) -> D {
        v.tau().iter().fold(D::from(0.0), |s, &t| s + t * t)
    }
}

/// g = (y, z) of a body point (the arm moves in the y-z plane).
#[derive(Debug)]
struct PlanarPosition(BodyPoint);

impl NodeConstraint for PlanarPosition {
    fn name(&self) -> String {
        "hand".into()
    }
    fn rows(&self) -> usize {
        2
    }
    fn eval<D: Real>(&self, v: &NodeValues<'_, D>, out: &mut [D]) {
        let x = v.point(&self.0);
        out[0] = x[1];
        out[1] = x[2];
    }
}

/// g = tau_{n,0} cos(u_{n,1}) + z(u_n): a path constraint coupling torque and posture.
#[derive(Debug)]
struct Coupled(BodyPoint);

impl NodeConstraint for Coupled {
    fn name(&self) -> String {
        "coupled".into()
    }
    fn reads(&self) -> Reads {
        Reads::node_and_torque()
    }
    fn rows(&self) -> usize {
        1
    }
    fn eval<D: Real>(&self, v: &NodeValues<'_, D>, out: &mut [D]) {
        out[0] = v.tau()[0] * v.u()[1].cos() + v.point(&self.0)[2];
    }
}

/// The arm from u = (20, 100) deg to rest, every custom piece on, N intervals.
fn full_problem(n: usize, free: bool) -> OptimalControlProblem {
    let (system, hand) = arm();
    let mut b = ProblemBuilder::new(system, 0.6, n)
        .initial_deg(&[20.0, 100.0])
        .criterion("min_effort")
        .custom_cost(3.0, CustomCost::sum(Tracking(hand.clone())))
        .custom_cost(0.5, CustomCost::sum(Stencil(hand.clone())))
        .custom_cost(2.0, CustomCost::at_time(Tracking(hand.clone()), 0.3))
        .custom_constraint(CustomConstraint::equal_at_time(
            PlanarPosition(hand.clone()),
            0.36,
            vec![0.05, 0.4],
        ))
        .custom_constraint(CustomConstraint::path(
            Coupled(hand),
            vec![-10.0],
            vec![10.0],
        ));
    if free {
        b = b.initial_free();
    }
    b.build().unwrap()
}

fn random_point(t: &Transcription, seed: u64) -> Vec<f64> {
    perturbed_start(t, 0.4, 0.1, seed)
}

/// max |a - b| / max |b|.
fn relative(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let err = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    err / scale
}

/// sigma grad f + J^T lambda (dense).
fn lagrangian_gradient(nlp: &mut Transcription, x: &[f64], sigma: f64, lambda: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut g = vec![0.0; n];
    nlp.objective_gradient(x, true, &mut g);
    g.iter_mut().for_each(|v| *v *= sigma);
    let structure = nlp.jacobian_structure();
    let mut values = vec![0.0; structure.len()];
    nlp.jacobian_values(x, true, &mut values);
    for (&(r, c), v) in structure.iter().zip(&values) {
        g[c] += lambda[r] * v;
    }
    g
}

fn central_differences_agree(free: bool) {
    let p = full_problem(10, free);
    let guess = default_guess(&p);
    let mut nlp = Transcription::new(p, &guess).unwrap().without_scaling();
    let x = random_point(&nlp, 7 + free as u64);
    let (n, m) = (nlp.num_variables(), nlp.num_constraints());
    let lambda: Vec<f64> = (0..m)
        .map(|i| ((i * 7919 % 13) as f64 - 6.0) / 6.0)
        .collect();
    let sigma = 0.8;
    let h = 1e-5;
    let shifted = |x: &[f64], j: usize, s: f64| {
        let mut y = x.to_vec();
        y[j] += s * h * x[j].abs().max(1.0);
        y
    };
    let step = |j: usize| 2.0 * h * x[j].abs().max(1.0);

    // Gradient.
    let mut grad = vec![0.0; n];
    nlp.objective_gradient(&x, true, &mut grad);
    let fd: Vec<f64> = (0..n)
        .map(|j| {
            let fp = nlp.objective(&shifted(&x, j, 1.0), true).unwrap();
            let fm = nlp.objective(&shifted(&x, j, -1.0), true).unwrap();
            (fp - fm) / step(j)
        })
        .collect();
    let e_grad = relative(&grad, &fd);

    // Jacobian (dense, from the sparse values).
    let structure = nlp.jacobian_structure();
    let mut values = vec![0.0; structure.len()];
    nlp.jacobian_values(&x, true, &mut values);
    let mut jac = vec![0.0; m * n];
    for (&(r, c), v) in structure.iter().zip(&values) {
        jac[r * n + c] += v;
    }
    let mut fd_jac = vec![0.0; m * n];
    for j in 0..n {
        let (mut gp, mut gm) = (vec![0.0; m], vec![0.0; m]);
        nlp.constraints(&shifted(&x, j, 1.0), true, &mut gp);
        nlp.constraints(&shifted(&x, j, -1.0), true, &mut gm);
        for r in 0..m {
            fd_jac[r * n + j] = (gp[r] - gm[r]) / step(j);
        }
    }
    let e_jac = relative(&jac, &fd_jac);

    // Hessian of the Lagrangian (dense lower triangle from the sparse values).
    let hs = nlp.hessian_structure();
    let mut hv = vec![0.0; hs.len()];
    nlp.hessian_values(&x, true, sigma, &lambda, &mut hv);
    let mut hess = vec![0.0; n * n];
    for (&(r, c), v) in hs.iter().zip(&hv) {
        hess[r * n + c] += v;
    }
    let mut fd_hess = vec![0.0; n * n];
    for j in 0..n {
        let gp = lagrangian_gradient(&mut nlp, &shifted(&x, j, 1.0), sigma, &lambda);
        let gm = lagrangian_gradient(&mut nlp, &shifted(&x, j, -1.0), sigma, &lambda);
        for i in j..n {
            fd_hess[i * n + j] = (gp[i] - gm[i]) / step(j);
        }
    }
    let e_hess = relative(&hess, &fd_hess);
    println!("u_0 free {free}: relative errors gradient {e_grad:.2e}, Jacobian {e_jac:.2e}, Hessian {e_hess:.2e}");
    assert!(e_grad < 1e-6, "gradient: {e_grad:e}");
    assert!(e_jac < 1e-6, "Jacobian: {e_jac:e}");
    assert!(e_hess < 1e-6, "Hessian: {e_hess:e}");
}

#[test]
fn nlp_derivatives_with_custom_terms_match_central_differences() {
    central_differences_agree(false);
    central_differences_agree(true);
}

#[test]
fn derivative_checker_finds_no_error_with_custom_terms() {
    for free in [false, true] {
        let p = full_problem(10, free);
        let guess = default_guess(&p);
        let mut nlp = Scaled::new(Transcription::new(p, &guess).unwrap());
        let x = random_point(&nlp.inner, 31 + free as u64);
        let m = nlp.num_constraints();
        let lambda: Vec<f64> = (0..m).map(|i| ((i * 31 % 7) as f64 - 3.0) / 3.0).collect();
        let settings = CheckSettings {
            step: 1e-6,
            tolerance: 1e-5,
            ..CheckSettings::default()
        };
        let report = check_derivatives(&mut nlp, &x, &lambda, 0.7, &settings).unwrap();
        println!("u_0 free {free}: {report}");
        assert!(report.is_ok(), "{report}");
        assert!(
            report.missing.is_empty(),
            "entries missing from the sparsity"
        );
    }
}

/// The distinct (row, column) entries (lower triangle) a Hessian contribution touches.
struct Pattern<'a> {
    layout: &'a Layout,
    entries: Vec<(usize, usize)>,
}

impl HessianSink for Pattern<'_> {
    fn add(&mut self, a: Var, b: Var, _value: f64) {
        if let (Some(i), Some(j)) = (self.layout.index(a), self.layout.index(b)) {
            let key = (i.max(j), i.min(j));
            if !self.entries.contains(&key) {
                self.entries.push(key);
            }
        }
    }
}

#[test]
fn a_node_term_adds_only_its_nodes_blocks_to_the_hessian_pattern() {
    let p = full_problem(10, true);
    let it = default_guess(&p);
    let dynamics = ReducedDynamics::new(&p.system);
    let ctx = Context {
        system: &p.system,
        dynamics: &dynamics,
    };
    let layout = dmocc::ocp::Layout {
        dofs: 2,
        intervals: 10,
        initial_free: true,
    };
    let node_of = |k: usize| {
        (0..=10)
            .flat_map(|n| {
                (0..2).flat_map(move |i| [(Var::U(n, i), n), (Var::Tau(n.min(9), i), n.min(9))])
            })
            .find(|(v, _)| layout.index(*v) == Some(k))
            .unwrap()
    };
    // Tracking reads u_n: entries (u_n, u_n) only, 3 per node (d = 2 lower triangle).
    let mut pattern = Pattern {
        layout: &layout,
        entries: Vec::new(),
    };
    CustomCost::sum(Tracking(BodyPoint::new(
        &p.system,
        1,
        &Vector3::new(0.0, 0.33, 0.0),
    )))
    .hessian(&ctx, &it, &mut pattern);
    assert_eq!(pattern.entries.len(), 3 * 11);
    for &(r, c) in &pattern.entries {
        let ((a, na), (b, nb)) = (node_of(r), node_of(c));
        assert!(
            matches!((a, b), (Var::U(..), Var::U(..))) && na == nb,
            "{a:?} {b:?}"
        );
    }
    // Effort reads tau_n: entries (tau_n, tau_n) only.
    let mut pattern = Pattern {
        layout: &layout,
        entries: Vec::new(),
    };
    CustomCost::sum(Effort).hessian(&ctx, &it, &mut pattern);
    assert_eq!(pattern.entries.len(), 3 * 10);
    for &(r, c) in &pattern.entries {
        let ((a, na), (b, nb)) = (node_of(r), node_of(c));
        assert!(
            matches!((a, b), (Var::Tau(..), Var::Tau(..))) && na == nb,
            "{a:?} {b:?}"
        );
    }
}

/// The arm's reach of scenarios/two_link_arm.toml, here in a vertical plane (with
/// gravity), N = 30.
fn reach(criterion: Option<Criterion>) -> ProblemBuilder {
    let (system, _) = arm();
    let b = ProblemBuilder::new(system, 0.6, 30)
        .initial_deg(&[20.0, 100.0])
        .joint_bounds_deg(&[(-90.0, 180.0), (0.0, 160.0)])
        .final_point(1, [0.0, 0.33, 0.0], [0.0, -0.15, 0.40]);
    match criterion {
        Some(c) => b.weighted_criterion(c),
        None => b.criterion("min_effort"),
    }
}

/// Solves both problems with the default options; asserts the same optimum and iterates.
fn same_optimum(label: &str, built_in: &OptimalControlProblem, custom: &OptimalControlProblem) {
    let a = built_in.solve(&SolveOptions::default()).unwrap();
    let b = custom.solve(&SolveOptions::default()).unwrap();
    assert_eq!(a.status, Status::Succeeded, "{label}");
    assert_eq!(b.status, Status::Succeeded, "{label}");
    let rel = (a.objective - b.objective).abs() / a.objective.abs();
    let du = a
        .trajectory
        .u
        .iter()
        .flatten()
        .zip(b.trajectory.u.iter().flatten())
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    println!(
        "{label}: min_effort {:.12e} ({} iterations), AD effort {:.12e} ({} iterations): relative difference {rel:.1e}, largest joint difference {du:.1e} rad",
        a.objective, a.iterations, b.objective, b.iterations
    );
    assert!(rel < 1e-9, "{label}: objectives differ by {rel:e}");
    assert_eq!(a.iterations, b.iterations, "{label}: not the same iterates");
    assert!(du < 1e-7, "{label}: trajectories differ by {du:e} rad");
}

#[test]
fn the_ad_form_of_min_effort_reproduces_the_built_in_optimum() {
    let built_in = reach(None).build().unwrap();
    let custom = reach(Some(Criterion { terms: vec![] }))
        .custom_cost(1.0, CustomCost::sum(Effort))
        .build()
        .unwrap();
    assert_eq!(custom.criterion.name(), "custom:effort");
    same_optimum("arm", &built_in, &custom);
    // The index finger's min_effort (N = 50, joint limits active, about 30 iterations).
    let built_in = index_finger_problem("min_effort", 50).unwrap();
    let mut custom = built_in.clone();
    custom.criterion = Criterion::single(Arc::new(CustomCost::sum(Effort)));
    same_optimum("index finger", &built_in, &custom);
}

#[test]
fn a_via_point_constraint_holds_at_the_solution() {
    let (_, hand) = arm();
    let via = vec![0.15, 0.45];
    let t = 0.3;
    let free = reach(None).build().unwrap();
    let constrained = reach(None)
        .custom_constraint(CustomConstraint::equal_at_time(
            PlanarPosition(hand.clone()),
            t,
            via.clone(),
        ))
        .build()
        .unwrap();
    let node = 15;
    let a = free.solve(&SolveOptions::default()).unwrap();
    let b = constrained.solve(&SolveOptions::default()).unwrap();
    assert_eq!(b.status, Status::Succeeded);
    let miss = |s: &dmocc::ocp::solve::OcpSolution| {
        let x = hand.position(s.trajectory.nodes[node].q.as_slice());
        ((x[1] - via[0]).powi(2) + (x[2] - via[1]).powi(2)).sqrt()
    };
    println!(
        "via-point miss: without the constraint {:.3e} m (J = {:.6e}), with it {:.3e} m (J = {:.6e})",
        miss(&a),
        a.objective,
        miss(&b),
        b.objective
    );
    assert!(
        miss(&a) > 1e-2,
        "the via-point lies on the free optimum: no test"
    );
    assert!(miss(&b) < 1e-9, "via-point missed by {:e} m", miss(&b));
    let v = dmocc::ocp::custom::custom_violation(&constrained, &b.trajectory);
    assert!(v < 1e-9, "custom violation {v:e}");
    assert!(
        b.objective > a.objective,
        "the constraint cannot lower the optimum"
    );
}

#[test]
fn bad_custom_terms_are_refused_with_a_message() {
    let (_, hand) = arm();
    // Not a node time.
    let e = reach(None)
        .custom_cost(1.0, CustomCost::at_time(Tracking(hand.clone()), 0.31))
        .build()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("custom cost `tracking`") && e.contains("not a node time"),
        "{e}"
    );
    // A torque at the last node, where there is none.
    let e = reach(None)
        .custom_cost(1.0, CustomCost::at_time(Effort, 0.6))
        .build()
        .unwrap_err()
        .to_string();
    assert!(e.contains("exist at the nodes 0..=29"), "{e}");
    // Bounds of the wrong length.
    let e = reach(None)
        .custom_constraint(CustomConstraint::at_time(
            PlanarPosition(hand.clone()),
            0.3,
            vec![0.0],
            vec![1.0],
        ))
        .build()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("has 2 components but 1 lower and 1 upper bounds"),
        "{e}"
    );
    // A fixed node that violates its constraint.
    let p = reach(None)
        .custom_constraint(CustomConstraint::equal_at_time(
            PlanarPosition(hand.clone()),
            0.0,
            vec![0.0, 0.0],
        ))
        .build()
        .unwrap();
    let e = Transcription::new(p.clone(), &default_guess(&p))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("every value it reads is fixed"), "{e}");
    // The redundant transcription.
    let p = reach(None)
        .custom_constraint(CustomConstraint::equal_at_time(
            PlanarPosition(hand),
            0.3,
            vec![0.15, 0.45],
        ))
        .build()
        .unwrap();
    let options = SolveOptions {
        transcription: TranscriptionKind::Redundant,
        ..SolveOptions::default()
    };
    let e = p.solve(&options).unwrap_err().to_string();
    assert!(e.contains("no custom constraints"), "{e}");
    let p = reach(Some(Criterion { terms: vec![] }))
        .custom_cost(1.0, CustomCost::sum(Effort))
        .build()
        .unwrap();
    let e = p.solve(&options).unwrap_err().to_string();
    assert!(e.contains("custom:effort"), "{e}");
}

/// g = c (y, z) of a body point: the planar position in units of 1/c metres.
#[derive(Debug)]
struct ScaledPosition(BodyPoint, f64);

impl NodeConstraint for ScaledPosition {
    fn name(&self) -> String {
        "hand in other units".into()
    }
    fn rows(&self) -> usize {
        2
    }
    fn eval<D: Real>(&self, v: &NodeValues<'_, D>, out: &mut [D]) {
        let x = v.point(&self.0);
        out[0] = x[1] * self.1;
        out[1] = x[2] * self.1;
    }
}

/// A custom row is scaled by its own sensitivity at the start: the via-point constraint in
/// metres and in micrometres is the same scaled NLP (rows and Jacobian equal to rounding)
/// and the same solve (status, iterations, objective).
#[test]
fn a_custom_constraint_in_other_units_is_the_same_scaled_row() {
    let (_, hand) = arm();
    let via = [0.15, 0.45];
    let problem = |c: f64| {
        reach(None)
            .custom_constraint(CustomConstraint::equal_at_time(
                ScaledPosition(hand.clone(), c),
                0.3,
                vec![c * via[0], c * via[1]],
            ))
            .build()
            .unwrap()
    };
    let scaled_rows = |p: &OptimalControlProblem| {
        let t = Transcription::new(p.clone(), &default_guess(p)).unwrap();
        let d = t.variable_scaling();
        let mut s = Scaled::with_variables(t, d);
        let mut x = vec![0.0; s.num_variables()];
        s.initial_point(&mut x);
        let mut g = vec![0.0; s.num_constraints()];
        assert!(s.constraints(&x, true, &mut g));
        let mut jac = vec![0.0; s.jacobian_structure().len()];
        assert!(s.jacobian_values(&x, false, &mut jac));
        (g, jac)
    };
    let (metres, micrometres) = (problem(1.0), problem(1e6));
    let (ga, ja) = scaled_rows(&metres);
    let (gb, jb) = scaled_rows(&micrometres);
    let (dg, dj) = (relative(&ga, &gb), relative(&ja, &jb));
    println!("scaled rows differ by {dg:.1e}, scaled Jacobian by {dj:.1e}");
    assert!(dg < 1e-12 && dj < 1e-12, "{dg:e} {dj:e}");
    let a = metres.solve(&SolveOptions::default()).unwrap();
    let b = micrometres.solve(&SolveOptions::default()).unwrap();
    println!(
        "metres: {} J = {:.12e} in {}; micrometres: {} J = {:.12e} in {}",
        a.status, a.objective, a.iterations, b.status, b.objective, b.iterations
    );
    assert_eq!((a.status, b.status), (Status::Succeeded, Status::Succeeded));
    assert_eq!(a.iterations, b.iterations);
    assert!((a.objective - b.objective).abs() < 1e-12 * a.objective);
}
