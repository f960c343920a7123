//! A problem as Ipopt sees it after its user scaling: s_f f(x) and s_r g_r(x).
use super::problem::Problem;

/// Wraps a [`Problem`] with its [`Problem::scaling`] applied to objective and constraints
/// (variables stay unscaled), so that derivative checks compare entries of order one.
pub struct Scaled<P: Problem> {
    /// The wrapped problem.
    pub inner: P,
    objective: f64,
    rows: Vec<f64>,
    jacobian_rows: Vec<usize>,
}

impl<P: Problem> Scaled<P> {
    /// Wraps `inner` (no scaling: factors 1).
    pub fn new(inner: P) -> Self {
        let m = inner.num_constraints();
        let (objective, rows) = match inner.scaling() {
            Some(s) => (s.objective, s.constraints.unwrap_or_else(|| vec![1.0; m])),
            None => (1.0, vec![1.0; m]),
        };
        let jacobian_rows = inner.jacobian_structure().iter().map(|&(r, _)| r).collect();
        Scaled {
            inner,
            objective,
            rows,
            jacobian_rows,
        }
    }
}

impl<P: Problem> Problem for Scaled<P> {
    fn num_variables(&self) -> usize {
        self.inner.num_variables()
    }
    fn num_constraints(&self) -> usize {
        self.inner.num_constraints()
    }
    fn variable_bounds(&self, x_l: &mut [f64], x_u: &mut [f64]) {
        self.inner.variable_bounds(x_l, x_u)
    }
    /// s_r g_L and s_r g_U.
    fn constraint_bounds(&self, g_l: &mut [f64], g_u: &mut [f64]) {
        self.inner.constraint_bounds(g_l, g_u);
        for ((l, u), s) in g_l.iter_mut().zip(g_u.iter_mut()).zip(&self.rows) {
            *l *= s;
            *u *= s;
        }
    }
    fn initial_point(&self, x: &mut [f64]) {
        self.inner.initial_point(x)
    }
    /// s_f f(x).
    fn objective(&mut self, x: &[f64], new_x: bool) -> Option<f64> {
        self.inner.objective(x, new_x).map(|f| f * self.objective)
    }
    fn objective_gradient(&mut self, x: &[f64], new_x: bool, grad: &mut [f64]) -> bool {
        let ok = self.inner.objective_gradient(x, new_x, grad);
        grad.iter_mut().for_each(|v| *v *= self.objective);
        ok
    }
    /// s_r g_r(x).
    fn constraints(&mut self, x: &[f64], new_x: bool, g: &mut [f64]) -> bool {
        let ok = self.inner.constraints(x, new_x, g);
        g.iter_mut().zip(&self.rows).for_each(|(v, s)| *v *= s);
        ok
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.inner.jacobian_structure()
    }
    fn jacobian_values(&mut self, x: &[f64], new_x: bool, values: &mut [f64]) -> bool {
        let ok = self.inner.jacobian_values(x, new_x, values);
        for (v, &r) in values.iter_mut().zip(&self.jacobian_rows) {
            *v *= self.rows[r];
        }
        ok
    }
    fn has_exact_hessian(&self) -> bool {
        self.inner.has_exact_hessian()
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.inner.hessian_structure()
    }
    /// The inner Hessian with s_f sigma and s_r lambda_r.
    fn hessian_values(
        &mut self,
        x: &[f64],
        new_x: bool,
        obj_factor: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> bool {
        let scaled: Vec<f64> = lambda.iter().zip(&self.rows).map(|(l, s)| l * s).collect();
        self.inner
            .hessian_values(x, new_x, obj_factor * self.objective, &scaled, values)
    }
}
