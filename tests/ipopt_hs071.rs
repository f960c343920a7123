//! HS071 through the safe layer, its KKT conditions, settings variants, and the
//! Rust derivative checker (which must pass on HS071 and catch seeded errors).
//!
//! HS071 (Hock & Schittkowski 1981, problem 71):
//!   min x1 x4 (x1 + x2 + x3) + x3
//!   s.t. x1 x2 x3 x4 >= 25,  x1^2 + x2^2 + x3^2 + x4^2 = 40,  1 <= x <= 5,
//! x0 = (1, 5, 5, 1); f* = 17.014017145179164 at
//! x* = (1, 4.7429996, 3.8211499, 1.3794082) (Ipopt's hs071 example output).

use approx::assert_abs_diff_eq;
use dmocc::ipopt::{
    check_derivatives, CheckSettings, DerivativeKind, DerivativeTest, MuStrategy, Problem, Scaling,
    Settings, Solver, Status,
};

const F_STAR: f64 = 17.014017145179164;
const X_STAR: [f64; 4] = [1.0, 4.7429996, 3.8211499, 1.3794082];
const LAMBDA_STAR: [f64; 2] = [-0.55229366, 0.16146857];

/// HS071 with optional seeded defects for the derivative checker.
#[derive(Default)]
struct Hs071 {
    /// Add 1 to this Hessian entry.
    hessian_error: Option<(usize, usize)>,
    /// Leave this Hessian entry out of the structure.
    hessian_missing: Option<(usize, usize)>,
    /// Leave this Jacobian entry out of the structure.
    jacobian_missing: Option<(usize, usize)>,
    /// Report no exact Hessian (limited-memory).
    quasi_newton: bool,
    /// Provide user scaling.
    scaled: bool,
    /// Warm-start multipliers.
    warm: Option<(Vec<f64>, Vec<f64>, Vec<f64>)>,
}

impl Hs071 {
    fn full_jacobian(x: &[f64]) -> Vec<((usize, usize), f64)> {
        vec![
            ((0, 0), x[1] * x[2] * x[3]),
            ((0, 1), x[0] * x[2] * x[3]),
            ((0, 2), x[0] * x[1] * x[3]),
            ((0, 3), x[0] * x[1] * x[2]),
            ((1, 0), 2.0 * x[0]),
            ((1, 1), 2.0 * x[1]),
            ((1, 2), 2.0 * x[2]),
            ((1, 3), 2.0 * x[3]),
        ]
    }

    fn full_hessian(x: &[f64], s: f64, l: &[f64]) -> Vec<((usize, usize), f64)> {
        vec![
            ((0, 0), s * 2.0 * x[3] + l[1] * 2.0),
            ((1, 0), s * x[3] + l[0] * x[2] * x[3]),
            ((1, 1), l[1] * 2.0),
            ((2, 0), s * x[3] + l[0] * x[1] * x[3]),
            ((2, 1), l[0] * x[0] * x[3]),
            ((2, 2), l[1] * 2.0),
            ((3, 0), s * (2.0 * x[0] + x[1] + x[2]) + l[0] * x[1] * x[2]),
            ((3, 1), s * x[0] + l[0] * x[0] * x[2]),
            ((3, 2), s * x[0] + l[0] * x[0] * x[1]),
            ((3, 3), l[1] * 2.0),
        ]
    }
}

impl Problem for Hs071 {
    fn num_variables(&self) -> usize {
        4
    }
    fn num_constraints(&self) -> usize {
        2
    }
    fn variable_bounds(&self, x_l: &mut [f64], x_u: &mut [f64]) {
        x_l.fill(1.0);
        x_u.fill(5.0);
    }
    fn constraint_bounds(&self, g_l: &mut [f64], g_u: &mut [f64]) {
        g_l.copy_from_slice(&[25.0, 40.0]);
        g_u.copy_from_slice(&[f64::INFINITY, 40.0]);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&[1.0, 5.0, 5.0, 1.0]);
    }
    fn initial_multipliers(&self, lambda: &mut [f64], z_l: &mut [f64], z_u: &mut [f64]) -> bool {
        match &self.warm {
            Some((l, zl, zu)) => {
                lambda.copy_from_slice(l);
                z_l.copy_from_slice(zl);
                z_u.copy_from_slice(zu);
                true
            }
            None => false,
        }
    }
    fn objective(&mut self, x: &[f64], _new_x: bool) -> Option<f64> {
        Some(x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2])
    }
    fn objective_gradient(&mut self, x: &[f64], _new_x: bool, grad: &mut [f64]) -> bool {
        grad[0] = x[3] * (2.0 * x[0] + x[1] + x[2]);
        grad[1] = x[0] * x[3];
        grad[2] = x[0] * x[3] + 1.0;
        grad[3] = x[0] * (x[0] + x[1] + x[2]);
        true
    }
    fn constraints(&mut self, x: &[f64], _new_x: bool, g: &mut [f64]) -> bool {
        g[0] = x[0] * x[1] * x[2] * x[3];
        g[1] = x.iter().map(|v| v * v).sum();
        true
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        Hs071::full_jacobian(&[1.0; 4])
            .into_iter()
            .map(|(rc, _)| rc)
            .filter(|&rc| Some(rc) != self.jacobian_missing)
            .collect()
    }
    fn jacobian_values(&mut self, x: &[f64], _new_x: bool, values: &mut [f64]) -> bool {
        let kept: Vec<f64> = Hs071::full_jacobian(x)
            .into_iter()
            .filter(|&(rc, _)| Some(rc) != self.jacobian_missing)
            .map(|(_, v)| v)
            .collect();
        values.copy_from_slice(&kept);
        true
    }
    fn has_exact_hessian(&self) -> bool {
        !self.quasi_newton
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        Hs071::full_hessian(&[1.0; 4], 1.0, &[1.0; 2])
            .into_iter()
            .map(|(rc, _)| rc)
            .filter(|&rc| Some(rc) != self.hessian_missing)
            .collect()
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        _new_x: bool,
        obj_factor: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> bool {
        let kept: Vec<f64> = Hs071::full_hessian(x, obj_factor, lambda)
            .into_iter()
            .filter(|&(rc, _)| Some(rc) != self.hessian_missing)
            .map(|(rc, v)| {
                if Some(rc) == self.hessian_error {
                    v + 1.0
                } else {
                    v
                }
            })
            .collect();
        values.copy_from_slice(&kept);
        true
    }
    fn scaling(&self) -> Option<Scaling> {
        self.scaled.then(|| Scaling {
            objective: 0.5,
            variables: Some(vec![1.0, 0.5, 0.5, 1.0]),
            constraints: Some(vec![0.04, 0.025]),
        })
    }
}

fn assert_optimal(sol: &dmocc::ipopt::Solution, tol_x: f64) {
    assert_eq!(sol.status, Status::Succeeded, "status {}", sol.status);
    assert!(sol.status.is_success());
    assert_abs_diff_eq!(sol.objective, F_STAR, epsilon = 1e-8);
    for (xi, xs) in sol.x.iter().zip(X_STAR) {
        assert_abs_diff_eq!(*xi, xs, epsilon = tol_x);
    }
}

#[test]
fn hs071_solves_to_published_optimum() {
    let mut p = Hs071::default();
    let sol = Solver::new(Settings::default()).solve(&mut p).unwrap();
    assert_optimal(&sol, 1e-6);

    // Constraint values at the optimum: g0 = 25 (active), g1 = 40, up to
    // Ipopt's default bound relaxation (bound_relax_factor 1e-8 * 25).
    assert_abs_diff_eq!(sol.constraints[0], 25.0, epsilon = 1e-6);
    assert_abs_diff_eq!(sol.constraints[1], 40.0, epsilon = 1e-6);

    // Multipliers in Ipopt's sign convention (hs071 example output).
    for (l, ls) in sol.lambda.iter().zip(LAMBDA_STAR) {
        assert_abs_diff_eq!(*l, ls, epsilon = 1e-6);
    }

    // KKT: grad f + J^T lambda - z_L + z_U = 0.
    let x = sol.x.clone();
    let mut grad = [0.0; 4];
    p.objective_gradient(&x, true, &mut grad);
    let mut residual = grad;
    for ((r, c), v) in Hs071::full_jacobian(&x) {
        residual[c] += sol.lambda[r] * v;
    }
    for (j, r) in residual.iter().enumerate() {
        assert_abs_diff_eq!(r - sol.z_l[j] + sol.z_u[j], 0.0, epsilon = 1e-6);
    }
    // x1 sits at its lower bound 1: its multiplier is positive (~1.0879).
    assert!(sol.z_l[0] > 1.0, "z_l = {:?}", sol.z_l);
    assert!(sol.z_u.iter().all(|&z| z.abs() < 1e-6));

    // History and iteration count are consistent.
    assert!(sol.iterations > 3 && sol.iterations < 50);
    assert_eq!(sol.history.len(), sol.iterations + 1);
    assert_eq!(sol.history[0].iteration, 0);
    assert_abs_diff_eq!(
        sol.history.last().unwrap().objective,
        sol.objective,
        epsilon = 1e-9
    );
}

#[test]
fn hs071_variants_of_settings() {
    // Adaptive mu, explicit MUMPS, acceptable tolerance, pass-through option.
    let settings = Settings {
        mu_strategy: Some(MuStrategy::Adaptive),
        linear_solver: Some("mumps".into()),
        acceptable_tol: Some(1e-7),
        ..Settings::default()
    }
    .with_option("mu_init", 1e-2)
    .with_option("max_soc", 4);
    let sol = Solver::new(settings).solve(&mut Hs071::default()).unwrap();
    assert_optimal(&sol, 1e-6);

    // bound_relax_factor = 0: bounds and g0 >= 25 hold exactly, and the
    // objective is higher than the published (relaxed) value by about
    // |lambda_0| * 25e-8 = 1.4e-7.
    let sol = Solver::new(Settings {
        bound_relax_factor: Some(0.0),
        ..Settings::default()
    })
    .solve(&mut Hs071::default())
    .unwrap();
    assert_eq!(sol.status, Status::Succeeded);
    assert!(sol.x[0] >= 1.0);
    assert!(sol.constraints[0] >= 25.0 - 1e-9);
    let shift = sol.objective - F_STAR;
    assert!(shift > 1e-7 && shift < 2e-7, "shift {shift:e}");

    // Ipopt's own derivative test runs (its report goes to Ipopt's output).
    let sol = Solver::new(Settings {
        derivative_test: Some(DerivativeTest::SecondOrder),
        ..Settings::default()
    })
    .solve(&mut Hs071::default())
    .unwrap();
    assert_optimal(&sol, 1e-6);

    // User scaling gives the same optimum.
    let sol = Solver::default()
        .solve(&mut Hs071 {
            scaled: true,
            ..Hs071::default()
        })
        .unwrap();
    assert_optimal(&sol, 1e-6);

    // Limited-memory Hessian (has_exact_hessian = false).
    let sol = Solver::default()
        .solve(&mut Hs071 {
            quasi_newton: true,
            ..Hs071::default()
        })
        .unwrap();
    assert_optimal(&sol, 1e-5);

    // Iteration limit: Ok with status MaximumIterationsExceeded, last iterate kept.
    let sol = Solver::new(Settings {
        max_iter: 2,
        ..Settings::default()
    })
    .solve(&mut Hs071::default())
    .unwrap();
    assert_eq!(sol.status, Status::MaximumIterationsExceeded);
    assert_eq!(sol.iterations, 2);
    assert!(sol.x.iter().all(|v| (1.0..=5.0 + 1e-6).contains(v)));
}

#[test]
fn hs071_warm_start_converges_fast() {
    let cold = Solver::default().solve(&mut Hs071::default()).unwrap();
    let settings = Settings::default()
        .with_option("warm_start_bound_push", 1e-9)
        .with_option("warm_start_mult_bound_push", 1e-9)
        .with_option("mu_init", 1e-9);
    // Start from the optimum itself.
    struct FromOptimum(Hs071, Vec<f64>);
    impl Problem for FromOptimum {
        fn num_variables(&self) -> usize {
            4
        }
        fn num_constraints(&self) -> usize {
            2
        }
        fn variable_bounds(&self, a: &mut [f64], b: &mut [f64]) {
            self.0.variable_bounds(a, b)
        }
        fn constraint_bounds(&self, a: &mut [f64], b: &mut [f64]) {
            self.0.constraint_bounds(a, b)
        }
        fn initial_point(&self, x: &mut [f64]) {
            x.copy_from_slice(&self.1)
        }
        fn initial_multipliers(&self, l: &mut [f64], a: &mut [f64], b: &mut [f64]) -> bool {
            self.0.initial_multipliers(l, a, b)
        }
        fn objective(&mut self, x: &[f64], n: bool) -> Option<f64> {
            self.0.objective(x, n)
        }
        fn objective_gradient(&mut self, x: &[f64], n: bool, g: &mut [f64]) -> bool {
            self.0.objective_gradient(x, n, g)
        }
        fn constraints(&mut self, x: &[f64], n: bool, g: &mut [f64]) -> bool {
            self.0.constraints(x, n, g)
        }
        fn jacobian_structure(&self) -> Vec<(usize, usize)> {
            self.0.jacobian_structure()
        }
        fn jacobian_values(&mut self, x: &[f64], n: bool, v: &mut [f64]) -> bool {
            self.0.jacobian_values(x, n, v)
        }
        fn hessian_structure(&self) -> Vec<(usize, usize)> {
            self.0.hessian_structure()
        }
        fn hessian_values(&mut self, x: &[f64], n: bool, s: f64, l: &[f64], v: &mut [f64]) -> bool {
            self.0.hessian_values(x, n, s, l, v)
        }
    }
    let warm_problem = Hs071 {
        warm: Some((cold.lambda.clone(), cold.z_l.clone(), cold.z_u.clone())),
        ..Hs071::default()
    };
    let mut p = FromOptimum(warm_problem, cold.x.clone());
    let warm = Solver::new(settings).solve(&mut p).unwrap();
    assert!(warm.status.is_success(), "{}", warm.status);
    assert_abs_diff_eq!(warm.objective, F_STAR, epsilon = 1e-8);
    assert!(
        warm.iterations < cold.iterations,
        "warm {} vs cold {}",
        warm.iterations,
        cold.iterations
    );
}

#[test]
fn hs071_output_file_is_written() {
    let path = std::env::temp_dir().join(format!("dmocc_ipopt_hs071_{}.txt", std::process::id()));
    let _ = std::fs::remove_file(&path);
    let settings = Settings {
        output_file: Some(path.clone()),
        output_file_print_level: 5,
        ..Settings::default()
    };
    let sol = Solver::new(settings).solve(&mut Hs071::default()).unwrap();
    assert_optimal(&sol, 1e-6);
    let text = std::fs::read_to_string(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    assert!(text.contains("EXIT: Optimal Solution Found"), "{text}");
}

#[test]
fn hs071_reads_an_options_file_only_when_asked() {
    let path = std::env::temp_dir().join(format!("dmocc_ipopt_{}.opt", std::process::id()));
    std::fs::write(&path, "max_iter 1\n").unwrap();
    let settings = Settings {
        options_file: Some(path.clone()),
        ..Settings::default()
    };
    let sol = Solver::new(settings).solve(&mut Hs071::default()).unwrap();
    let _ = std::fs::remove_file(&path);
    assert_eq!(sol.status, Status::MaximumIterationsExceeded);
    assert_eq!(sol.iterations, 1);
}

fn lagrange_point() -> (Vec<f64>, Vec<f64>) {
    (X_STAR.to_vec(), LAMBDA_STAR.to_vec())
}

#[test]
fn derivative_checker_passes_on_hs071() {
    let (x, lambda) = lagrange_point();
    let settings = CheckSettings::default();
    for x in [x, vec![1.0, 5.0, 5.0, 1.0], vec![2.5, 1.5, 3.0, 4.0]] {
        let report = check_derivatives(&mut Hs071::default(), &x, &lambda, 1.0, &settings).unwrap();
        assert!(report.is_ok(), "{report}");
        assert!(report.passes(1e-6), "{report}");
        assert_eq!(report.gradient.checked, 4);
        assert_eq!(report.jacobian.checked, 8);
        assert_eq!(report.hessian.unwrap().checked, 10);
        assert!(report.missing.is_empty());
    }
    // sigma = 0 (constraint curvature only) passes too.
    let report =
        check_derivatives(&mut Hs071::default(), &X_STAR, &[2.0, -3.0], 0.0, &settings).unwrap();
    assert!(report.is_ok(), "{report}");
}

#[test]
fn derivative_checker_finds_wrong_hessian_entry() {
    let (x, lambda) = lagrange_point();
    let mut p = Hs071 {
        hessian_error: Some((3, 1)),
        ..Hs071::default()
    };
    let report = check_derivatives(&mut p, &x, &lambda, 1.0, &CheckSettings::default()).unwrap();
    assert!(!report.is_ok());
    assert!(report.gradient.max_rel_error < 1e-6);
    assert!(report.jacobian.max_rel_error < 1e-6);
    let worst = report.worst[0];
    assert_eq!(
        (worst.kind, worst.row, worst.col),
        (DerivativeKind::Hessian, 3, 1)
    );
    assert!(worst.in_sparsity);
    assert_abs_diff_eq!(worst.abs_error, 1.0, epsilon = 1e-5);
    assert_abs_diff_eq!(
        worst.analytic - worst.finite_difference,
        1.0,
        epsilon = 1e-5
    );
    // Only that entry is wrong.
    assert!(report.worst[1].rel_error < 1e-6);
}

#[test]
fn derivative_checker_finds_missing_sparsity_entries() {
    let (x, lambda) = lagrange_point();
    let mut p = Hs071 {
        hessian_missing: Some((2, 1)),
        ..Hs071::default()
    };
    let report = check_derivatives(&mut p, &x, &lambda, 1.0, &CheckSettings::default()).unwrap();
    assert!(!report.is_ok());
    let h = report.hessian.unwrap();
    assert_eq!(h.missing_from_sparsity, 1);
    assert_eq!(report.missing.len(), 1);
    let e = report.missing[0];
    assert_eq!(
        (e.kind, e.row, e.col, e.in_sparsity),
        (DerivativeKind::Hessian, 2, 1, false)
    );
    assert_eq!(e.analytic, 0.0);
    // The true value is lambda_0 * x1 * x4.
    assert_abs_diff_eq!(e.finite_difference, lambda[0] * x[0] * x[3], epsilon = 1e-6);
    assert!(report.to_string().contains("missing from sparsity"));

    let mut p = Hs071 {
        jacobian_missing: Some((0, 2)),
        ..Hs071::default()
    };
    let report = check_derivatives(&mut p, &x, &lambda, 1.0, &CheckSettings::default()).unwrap();
    assert!(!report.is_ok());
    assert_eq!(report.jacobian.missing_from_sparsity, 1);
    let e = report.missing[0];
    assert_eq!((e.kind, e.row, e.col), (DerivativeKind::Jacobian, 0, 2));
    assert_abs_diff_eq!(e.finite_difference, x[0] * x[1] * x[3], epsilon = 1e-6);
}

#[test]
fn concurrent_solves_are_serialised_and_correct() {
    let handles: Vec<_> = (0..4)
        .map(|_| {
            std::thread::spawn(|| {
                (0..5)
                    .map(|_| Solver::default().solve(&mut Hs071::default()).unwrap())
                    .collect::<Vec<_>>()
            })
        })
        .collect();
    for h in handles {
        for sol in h.join().unwrap() {
            assert_optimal(&sol, 1e-6);
        }
    }
}

#[test]
fn hs071_with_dmocc_linear_solver_matches_mumps() {
    // dmocc's own KKT solver (Ipopt's MA27 interface) against MUMPS: same
    // status, objective to 1e-9 relative, no more iterations.
    let mumps = Solver::new(Settings::default())
        .solve(&mut Hs071::default())
        .unwrap();
    let dmocc = Solver::new(Settings {
        linear_solver: Some("dmocc".into()),
        ..Settings::default()
    })
    .solve(&mut Hs071::default())
    .unwrap();
    assert_optimal(&dmocc, 1e-6);
    assert_eq!(dmocc.status, mumps.status);
    let rel = (dmocc.objective - mumps.objective).abs() / mumps.objective.abs();
    assert!(rel <= 1e-9, "relative difference {rel:e}");
    assert!(
        dmocc.iterations <= mumps.iterations,
        "dmocc {} > mumps {} iterations",
        dmocc.iterations,
        mumps.iterations
    );
    // MUMPS is still the default after a dmocc solve, and the real MA27
    // (absent here) is looked for in libhsl.so again, not silently ours.
    let again = Solver::new(Settings::default())
        .solve(&mut Hs071::default())
        .unwrap();
    assert_eq!(again.iterations, mumps.iterations);
}
