//! Hock–Schittkowski test problems against their published optima.
//!
//! Source of the optima: W. Hock, K. Schittkowski, "Test Examples for
//! Nonlinear Programming Codes", Lecture Notes in Economics and Mathematical
//! Systems 187, Springer 1981 (problems 1, 4, 6, 40).

use approx::assert_abs_diff_eq;
use dmocc::ipopt::{Problem, Settings, Solver, Status};

/// A small dense test problem given by plain functions (no exact Hessian
/// needed: each problem provides one anyway, in the dense lower triangle).
struct Dense {
    n: usize,
    m: usize,
    x_l: Vec<f64>,
    x_u: Vec<f64>,
    g_l: Vec<f64>,
    g_u: Vec<f64>,
    x0: Vec<f64>,
    f: fn(&[f64]) -> f64,
    grad: fn(&[f64], &mut [f64]),
    g: fn(&[f64], &mut [f64]),
    /// Dense row-major m x n Jacobian.
    jac: fn(&[f64], &mut [f64]),
    /// Dense lower triangle, row by row: (0,0), (1,0), (1,1), (2,0), ...
    hess: fn(&[f64], f64, &[f64], &mut [f64]),
}

impl Problem for Dense {
    fn num_variables(&self) -> usize {
        self.n
    }
    fn num_constraints(&self) -> usize {
        self.m
    }
    fn variable_bounds(&self, x_l: &mut [f64], x_u: &mut [f64]) {
        x_l.copy_from_slice(&self.x_l);
        x_u.copy_from_slice(&self.x_u);
    }
    fn constraint_bounds(&self, g_l: &mut [f64], g_u: &mut [f64]) {
        g_l.copy_from_slice(&self.g_l);
        g_u.copy_from_slice(&self.g_u);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x0);
    }
    fn objective(&mut self, x: &[f64], _new_x: bool) -> Option<f64> {
        Some((self.f)(x))
    }
    fn objective_gradient(&mut self, x: &[f64], _new_x: bool, grad: &mut [f64]) -> bool {
        (self.grad)(x, grad);
        true
    }
    fn constraints(&mut self, x: &[f64], _new_x: bool, g: &mut [f64]) -> bool {
        (self.g)(x, g);
        true
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        (0..self.m)
            .flat_map(|i| (0..self.n).map(move |j| (i, j)))
            .collect()
    }
    fn jacobian_values(&mut self, x: &[f64], _new_x: bool, values: &mut [f64]) -> bool {
        (self.jac)(x, values);
        true
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        (0..self.n)
            .flat_map(|i| (0..=i).map(move |j| (i, j)))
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
        (self.hess)(x, obj_factor, lambda, values);
        true
    }
}

const INF: f64 = f64::INFINITY;

fn none(_: &[f64], _: &mut [f64]) {}

/// Rosenbrock (HS1 without its inactive bound x2 >= -1.5): unconstrained.
/// min 100 (x2 - x1^2)^2 + (1 - x1)^2, x0 = (-1.2, 1); x* = (1, 1), f* = 0.
fn rosenbrock() -> Dense {
    Dense {
        n: 2,
        m: 0,
        x_l: vec![-INF; 2],
        x_u: vec![INF; 2],
        g_l: vec![],
        g_u: vec![],
        x0: vec![-1.2, 1.0],
        f: |x| 100.0 * (x[1] - x[0] * x[0]).powi(2) + (1.0 - x[0]).powi(2),
        grad: |x, g| {
            g[0] = -400.0 * x[0] * (x[1] - x[0] * x[0]) - 2.0 * (1.0 - x[0]);
            g[1] = 200.0 * (x[1] - x[0] * x[0]);
        },
        g: none,
        jac: none,
        hess: |x, s, _, h| {
            h[0] = s * (1200.0 * x[0] * x[0] - 400.0 * x[1] + 2.0);
            h[1] = s * (-400.0 * x[0]);
            h[2] = s * 200.0;
        },
    }
}

/// HS4: min (x1 + 1)^3 / 3 + x2,  s.t. 1 <= x1, 0 <= x2; x0 = (1.125, 0.125).
/// Both bounds active: x* = (1, 0), f* = 8/3.
fn hs4() -> Dense {
    Dense {
        n: 2,
        m: 0,
        x_l: vec![1.0, 0.0],
        x_u: vec![INF; 2],
        g_l: vec![],
        g_u: vec![],
        x0: vec![1.125, 0.125],
        f: |x| (x[0] + 1.0).powi(3) / 3.0 + x[1],
        grad: |x, g| {
            g[0] = (x[0] + 1.0).powi(2);
            g[1] = 1.0;
        },
        g: none,
        jac: none,
        hess: |x, s, _, h| {
            h[0] = s * 2.0 * (x[0] + 1.0);
            h[1] = 0.0;
            h[2] = 0.0;
        },
    }
}

/// HS6: min (1 - x1)^2  s.t. 10 (x2 - x1^2) = 0; x0 = (-1.2, 1);
/// x* = (1, 1), f* = 0.
fn hs6() -> Dense {
    Dense {
        n: 2,
        m: 1,
        x_l: vec![-INF; 2],
        x_u: vec![INF; 2],
        g_l: vec![0.0],
        g_u: vec![0.0],
        x0: vec![-1.2, 1.0],
        f: |x| (1.0 - x[0]).powi(2),
        grad: |x, g| {
            g[0] = -2.0 * (1.0 - x[0]);
            g[1] = 0.0;
        },
        g: |x, g| g[0] = 10.0 * (x[1] - x[0] * x[0]),
        jac: |x, j| {
            j[0] = -20.0 * x[0];
            j[1] = 10.0;
        },
        hess: |_, s, l, h| {
            h[0] = 2.0 * s - 20.0 * l[0];
            h[1] = 0.0;
            h[2] = 0.0;
        },
    }
}

/// HS40: min -x1 x2 x3 x4  s.t. x1^3 + x2^2 = 1, x1^2 x4 - x3 = 0, x4^2 - x2 = 0;
/// x0 = (0.8, 0.8, 0.8, 0.8); x* = (2^(-1/3), 2^(-1/2), 2^(-11/12), 2^(-1/4)), f* = -0.25.
fn hs40() -> Dense {
    Dense {
        n: 4,
        m: 3,
        x_l: vec![-INF; 4],
        x_u: vec![INF; 4],
        g_l: vec![1.0, 0.0, 0.0],
        g_u: vec![1.0, 0.0, 0.0],
        x0: vec![0.8; 4],
        f: |x| -x[0] * x[1] * x[2] * x[3],
        grad: |x, g| {
            g[0] = -x[1] * x[2] * x[3];
            g[1] = -x[0] * x[2] * x[3];
            g[2] = -x[0] * x[1] * x[3];
            g[3] = -x[0] * x[1] * x[2];
        },
        g: |x, g| {
            g[0] = x[0].powi(3) + x[1] * x[1];
            g[1] = x[0] * x[0] * x[3] - x[2];
            g[2] = x[3] * x[3] - x[1];
        },
        jac: |x, j| {
            j.copy_from_slice(&[
                3.0 * x[0] * x[0],
                2.0 * x[1],
                0.0,
                0.0,
                2.0 * x[0] * x[3],
                0.0,
                -1.0,
                x[0] * x[0],
                0.0,
                -1.0,
                0.0,
                2.0 * x[3],
            ]);
        },
        hess: |x, s, l, h| {
            h.copy_from_slice(&[
                // (0,0)
                l[0] * 6.0 * x[0] + l[1] * 2.0 * x[3],
                // (1,0), (1,1)
                -s * x[2] * x[3],
                l[0] * 2.0,
                // (2,0), (2,1), (2,2)
                -s * x[1] * x[3],
                -s * x[0] * x[3],
                0.0,
                // (3,0), (3,1), (3,2), (3,3)
                -s * x[1] * x[2] + l[1] * 2.0 * x[0],
                -s * x[0] * x[2],
                -s * x[0] * x[1],
                l[2] * 2.0,
            ]);
        },
    }
}

fn solve(mut p: Dense) -> dmocc::ipopt::Solution {
    let sol = Solver::new(Settings::default()).solve(&mut p).unwrap();
    assert_eq!(sol.status, Status::Succeeded, "status {}", sol.status);
    sol
}

#[test]
fn rosenbrock_unconstrained() {
    let sol = solve(rosenbrock());
    assert_abs_diff_eq!(sol.objective, 0.0, epsilon = 1e-12);
    assert_abs_diff_eq!(sol.x[0], 1.0, epsilon = 1e-6);
    assert_abs_diff_eq!(sol.x[1], 1.0, epsilon = 1e-6);
    assert!(sol.constraints.is_empty() && sol.lambda.is_empty());
    assert!(sol.z_l.iter().chain(&sol.z_u).all(|&z| z == 0.0));
}

#[test]
fn hs4_active_bounds() {
    let sol = solve(hs4());
    assert_abs_diff_eq!(sol.objective, 8.0 / 3.0, epsilon = 1e-7);
    assert_abs_diff_eq!(sol.x[0], 1.0, epsilon = 1e-6);
    assert_abs_diff_eq!(sol.x[1], 0.0, epsilon = 1e-6);
    // Both lower bounds are active: z_L = grad f = ((x1 + 1)^2, 1) = (4, 1).
    assert_abs_diff_eq!(sol.z_l[0], 4.0, epsilon = 1e-6);
    assert_abs_diff_eq!(sol.z_l[1], 1.0, epsilon = 1e-6);
}

#[test]
fn hs6_equality_constrained() {
    let sol = solve(hs6());
    assert_abs_diff_eq!(sol.objective, 0.0, epsilon = 1e-10);
    assert_abs_diff_eq!(sol.x[0], 1.0, epsilon = 1e-6);
    assert_abs_diff_eq!(sol.x[1], 1.0, epsilon = 1e-6);
    assert_abs_diff_eq!(sol.constraints[0], 0.0, epsilon = 1e-8);
}

#[test]
fn hs40_equality_constrained() {
    let sol = solve(hs40());
    let x_star = [
        2f64.powf(-1.0 / 3.0),
        2f64.powf(-0.5),
        2f64.powf(-11.0 / 12.0),
        2f64.powf(-0.25),
    ];
    assert_abs_diff_eq!(sol.objective, -0.25, epsilon = 1e-8);
    for (x, xs) in sol.x.iter().zip(x_star) {
        assert_abs_diff_eq!(*x, xs, epsilon = 1e-6);
    }
    // KKT without bounds: grad f + J^T lambda = 0.
    let mut p = hs40();
    let mut grad = [0.0; 4];
    let mut jac = [0.0; 12];
    p.objective_gradient(&sol.x, true, &mut grad);
    p.jacobian_values(&sol.x, false, &mut jac);
    for j in 0..4 {
        let r = grad[j] + (0..3).map(|i| jac[4 * i + j] * sol.lambda[i]).sum::<f64>();
        assert_abs_diff_eq!(r, 0.0, epsilon = 1e-7);
    }
}

#[test]
fn hs_problems_pass_the_derivative_checker() {
    use dmocc::ipopt::{check_derivatives, CheckSettings};
    for (mut p, lambda) in [
        (rosenbrock(), vec![]),
        (hs4(), vec![]),
        (hs6(), vec![0.7]),
        (hs40(), vec![0.3, -0.2, 0.5]),
    ] {
        let x = p.x0.clone();
        let report =
            check_derivatives(&mut p, &x, &lambda, 1.5, &CheckSettings::default()).unwrap();
        assert!(report.is_ok(), "{report}");
    }
}

#[test]
fn dmocc_linear_solver_matches_mumps_on_every_problem() {
    // dmocc's own KKT solver (Ipopt's MA27 interface, crate dmocc-kkt)
    // against MUMPS: same status, objective to 1e-9 relative (absolute for
    // the zero optimum of Rosenbrock), no more iterations.
    for (name, make) in [
        ("rosenbrock", rosenbrock as fn() -> Dense),
        ("hs4", hs4),
        ("hs6", hs6),
        ("hs40", hs40),
    ] {
        let mumps = Solver::new(Settings::default()).solve(&mut make()).unwrap();
        let ours = Solver::new(Settings {
            linear_solver: Some("dmocc".into()),
            ..Settings::default()
        })
        .solve(&mut make())
        .unwrap();
        assert_eq!(ours.status, mumps.status, "{name}");
        let diff = (ours.objective - mumps.objective).abs();
        assert!(
            diff <= 1e-9 * mumps.objective.abs().max(1.0),
            "{name}: {} vs {}",
            ours.objective,
            mumps.objective
        );
        assert!(
            ours.iterations <= mumps.iterations,
            "{name}: {} > {} iterations",
            ours.iterations,
            mumps.iterations
        );
    }
}
