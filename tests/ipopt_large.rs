//! A larger sparse problem (n = 2000): the solve and the derivative checker
//! scale to the sizes the OCP layer produces.
//!
//! min  sum_i (x_i - 1)^2 / 2 + sum_i (x_{i+1} - x_i)^2 / 2
//! s.t. x_{2k}^2 + x_{2k+1}^2 <= 1   (k < n / 2, n even).
//! Strictly convex; the KKT conditions hold at x_i = t = 1/sqrt(2) with
//! lambda_k = (1 - t) / (2 t) > 0 (strict complementarity), so
//! f* = n (1 - t)^2 / 2.

use std::time::Instant;

use dmocc::ipopt::{check_derivatives, CheckSettings, Problem, Solver, Status};

struct Chain {
    n: usize,
}

impl Problem for Chain {
    fn num_variables(&self) -> usize {
        self.n
    }
    fn num_constraints(&self) -> usize {
        self.n / 2
    }
    fn variable_bounds(&self, x_l: &mut [f64], x_u: &mut [f64]) {
        x_l.fill(f64::NEG_INFINITY);
        x_u.fill(f64::INFINITY);
    }
    fn constraint_bounds(&self, g_l: &mut [f64], g_u: &mut [f64]) {
        g_l.fill(f64::NEG_INFINITY);
        g_u.fill(1.0);
    }
    fn initial_point(&self, x: &mut [f64]) {
        for (i, xi) in x.iter_mut().enumerate() {
            *xi = 0.1 * (i % 7) as f64;
        }
    }
    fn objective(&mut self, x: &[f64], _new_x: bool) -> Option<f64> {
        let target: f64 = x.iter().map(|v| 0.5 * (v - 1.0).powi(2)).sum();
        let coupling: f64 = x.windows(2).map(|w| 0.5 * (w[1] - w[0]).powi(2)).sum();
        Some(target + coupling)
    }
    fn objective_gradient(&mut self, x: &[f64], _new_x: bool, grad: &mut [f64]) -> bool {
        for (g, v) in grad.iter_mut().zip(x) {
            *g = v - 1.0;
        }
        for i in 0..self.n - 1 {
            let d = x[i + 1] - x[i];
            grad[i] -= d;
            grad[i + 1] += d;
        }
        true
    }
    fn constraints(&mut self, x: &[f64], _new_x: bool, g: &mut [f64]) -> bool {
        for (k, gk) in g.iter_mut().enumerate() {
            *gk = x[2 * k].powi(2) + x[2 * k + 1].powi(2);
        }
        true
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        (0..self.n / 2)
            .flat_map(|k| [(k, 2 * k), (k, 2 * k + 1)])
            .collect()
    }
    fn jacobian_values(&mut self, x: &[f64], _new_x: bool, values: &mut [f64]) -> bool {
        for (v, xi) in values.iter_mut().zip(x) {
            *v = 2.0 * xi;
        }
        true
    }
    /// Diagonal entries first, then the subdiagonal (i + 1, i).
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        (0..self.n)
            .map(|i| (i, i))
            .chain((0..self.n - 1).map(|i| (i + 1, i)))
            .collect()
    }
    fn hessian_values(
        &mut self,
        _x: &[f64],
        _new_x: bool,
        obj_factor: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> bool {
        let n = self.n;
        let (diag, sub) = values.split_at_mut(n);
        for (i, h) in diag.iter_mut().enumerate() {
            let neighbours = if i == 0 || i == n - 1 { 1.0 } else { 2.0 };
            *h = obj_factor * (1.0 + neighbours) + 2.0 * lambda[i / 2];
        }
        sub.fill(-obj_factor);
        true
    }
}

#[test]
fn chain_of_2000_solves_to_closed_form_optimum() {
    let n = 2000;
    let sol = Solver::default().solve(&mut Chain { n }).unwrap();
    assert_eq!(sol.status, Status::Succeeded);
    let t = 0.5f64.sqrt();
    let f_star = n as f64 * (1.0 - t).powi(2) / 2.0;
    assert!(
        (sol.objective - f_star).abs() < 1e-7 * f_star,
        "{} vs {f_star}",
        sol.objective
    );
    let dev = sol.x.iter().map(|x| (x - t).abs()).fold(0.0, f64::max);
    assert!(
        dev < 1e-6,
        "max deviation {dev:e}, x[..4] = {:?}",
        &sol.x[..4]
    );
    let c = (1.0 - t) / (2.0 * t);
    for (k, l) in sol.lambda.iter().enumerate() {
        assert!((l - c).abs() < 1e-6, "lambda[{k}] = {l}");
    }
}

#[test]
fn derivative_check_of_2000_variables_is_fast_and_passes() {
    let n = 2000;
    let mut p = Chain { n };
    let x: Vec<f64> = (0..n).map(|i| ((i * 37) % 11) as f64 / 5.0 - 1.0).collect();
    let lambda: Vec<f64> = (0..n / 2).map(|i| ((i * 13) % 5) as f64 / 4.0).collect();
    let start = Instant::now();
    let report = check_derivatives(&mut p, &x, &lambda, 0.7, &CheckSettings::default()).unwrap();
    let elapsed = start.elapsed();
    assert!(report.is_ok(), "{report}");
    assert_eq!(report.jacobian.checked, n);
    assert_eq!(report.hessian.unwrap().checked, 2 * n - 1);
    assert!(elapsed.as_secs_f64() < 30.0, "took {elapsed:?}");
    eprintln!("derivative check of n = {n}: {elapsed:?}");
}
