//! HS071 with the safe Ipopt layer:
//! min x1 x4 (x1 + x2 + x3) + x3  s.t.  x1 x2 x3 x4 >= 25,  |x|^2 = 40,  1 <= x <= 5.
use dmocc::ipopt::{Problem, Settings, Solver};

struct Hs071;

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
    fn objective(&mut self, x: &[f64], _: bool) -> Option<f64> {
        Some(x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2])
    }
    fn objective_gradient(&mut self, x: &[f64], _: bool, g: &mut [f64]) -> bool {
        g.copy_from_slice(&[
            x[3] * (2.0 * x[0] + x[1] + x[2]),
            x[0] * x[3],
            x[0] * x[3] + 1.0,
            x[0] * (x[0] + x[1] + x[2]),
        ]);
        true
    }
    fn constraints(&mut self, x: &[f64], _: bool, g: &mut [f64]) -> bool {
        g.copy_from_slice(&[x.iter().product(), x.iter().map(|v| v * v).sum()]);
        true
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        (0..2).flat_map(|i| (0..4).map(move |j| (i, j))).collect()
    }
    fn jacobian_values(&mut self, x: &[f64], _: bool, v: &mut [f64]) -> bool {
        let p: f64 = x.iter().product();
        for j in 0..4 {
            v[j] = p / x[j];
            v[4 + j] = 2.0 * x[j];
        }
        true
    }
    // No exact Hessian: the solver switches to a limited-memory quasi-Newton approximation.
    fn has_exact_hessian(&self) -> bool {
        false
    }
}

fn main() -> Result<(), dmocc::ipopt::Error> {
    let solution = Solver::new(Settings::default()).solve(&mut Hs071)?;
    println!(
        "status    = {} after {} iterations",
        solution.status, solution.iterations
    );
    println!("objective = {:.12}", solution.objective);
    println!("x         = {:?}", solution.x);
    Ok(())
}
