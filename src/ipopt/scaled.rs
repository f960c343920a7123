//! A problem as Ipopt sees it after its scaling: s_f f(x), s_r g_r(x) in the variables
//! x~ = d x.
//!
//! Handing Ipopt the scaled problem itself (rather than asking for its user scaling) makes
//! every one of its tolerances, `constr_viol_tol`, `dual_inf_tol` and `compl_inf_tol`
//! included, relative to the problem's own scales: the same physical problem in other
//! units is then the same NLP to rounding.
use super::problem::Problem;

/// Wraps a [`Problem`] with its [`Problem::scaling`] applied to objective, constraints
/// and variables. Its own `scaling()` is None: Ipopt sees the scaled problem as given.
pub struct Scaled<P: Problem> {
    /// The wrapped problem.
    pub inner: P,
    objective: f64,
    rows: Vec<f64>,
    variables: Vec<f64>,
    jacobian_rows_cols: Vec<(usize, usize)>,
    hessian_pairs: Vec<(usize, usize)>,
    x: Vec<f64>,
    lambda: Vec<f64>,
}

impl<P: Problem> Scaled<P> {
    /// Wraps `inner` with the factors of its `scaling()` (1 where it has none).
    pub fn new(inner: P) -> Self {
        let (n, m) = (inner.num_variables(), inner.num_constraints());
        let (objective, rows, variables) = match inner.scaling() {
            Some(s) => (
                s.objective,
                s.constraints.unwrap_or_else(|| vec![1.0; m]),
                s.variables.unwrap_or_else(|| vec![1.0; n]),
            ),
            None => (1.0, vec![1.0; m], vec![1.0; n]),
        };
        let jacobian_rows_cols = inner.jacobian_structure();
        let hessian_pairs = if inner.has_exact_hessian() {
            inner.hessian_structure()
        } else {
            Vec::new()
        };
        Scaled {
            inner,
            objective,
            rows,
            variables,
            jacobian_rows_cols,
            hessian_pairs,
            x: vec![0.0; n],
            lambda: vec![0.0; m],
        }
    }

    /// Wraps `inner` as [`Scaled::new`] does, with the variable factors `d` (x~ = d x) in
    /// place of those of its `scaling()`.
    pub fn with_variables(inner: P, d: Vec<f64>) -> Self {
        let mut s = Scaled::new(inner);
        assert_eq!(d.len(), s.variables.len(), "one factor per variable");
        s.variables = d;
        s
    }

    /// The unscaled point x = x~ / d of a scaled one.
    pub fn unscale(&self, x_scaled: &[f64]) -> Vec<f64> {
        x_scaled
            .iter()
            .zip(&self.variables)
            .map(|(x, d)| x / d)
            .collect()
    }

    /// The factors (s_f, s_r, d).
    pub fn factors(&self) -> (f64, &[f64], &[f64]) {
        (self.objective, &self.rows, &self.variables)
    }

    fn load(&mut self, x_scaled: &[f64]) {
        for ((x, xs), d) in self.x.iter_mut().zip(x_scaled).zip(&self.variables) {
            *x = xs / d;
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
    /// d x_L and d x_U.
    fn variable_bounds(&self, x_l: &mut [f64], x_u: &mut [f64]) {
        self.inner.variable_bounds(x_l, x_u);
        for ((l, u), d) in x_l.iter_mut().zip(x_u.iter_mut()).zip(&self.variables) {
            *l *= d;
            *u *= d;
        }
    }
    /// s_r g_L and s_r g_U.
    fn constraint_bounds(&self, g_l: &mut [f64], g_u: &mut [f64]) {
        self.inner.constraint_bounds(g_l, g_u);
        for ((l, u), s) in g_l.iter_mut().zip(g_u.iter_mut()).zip(&self.rows) {
            *l *= s;
            *u *= s;
        }
    }
    /// d x_0.
    fn initial_point(&self, x: &mut [f64]) {
        self.inner.initial_point(x);
        x.iter_mut().zip(&self.variables).for_each(|(v, d)| *v *= d);
    }
    /// s_f f(x).
    fn objective(&mut self, x: &[f64], new_x: bool) -> Option<f64> {
        self.load(x);
        self.inner
            .objective(&self.x, new_x)
            .map(|f| f * self.objective)
    }
    /// s_f grad f(x) / d.
    fn objective_gradient(&mut self, x: &[f64], new_x: bool, grad: &mut [f64]) -> bool {
        self.load(x);
        let ok = self.inner.objective_gradient(&self.x, new_x, grad);
        for (g, d) in grad.iter_mut().zip(&self.variables) {
            *g *= self.objective / d;
        }
        ok
    }
    /// s_r g_r(x).
    fn constraints(&mut self, x: &[f64], new_x: bool, g: &mut [f64]) -> bool {
        self.load(x);
        let ok = self.inner.constraints(&self.x, new_x, g);
        g.iter_mut().zip(&self.rows).for_each(|(v, s)| *v *= s);
        ok
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.inner.jacobian_structure()
    }
    /// s_r dg_r/dx_c / d_c.
    fn jacobian_values(&mut self, x: &[f64], new_x: bool, values: &mut [f64]) -> bool {
        self.load(x);
        let ok = self.inner.jacobian_values(&self.x, new_x, values);
        for (v, &(r, c)) in values.iter_mut().zip(&self.jacobian_rows_cols) {
            *v *= self.rows[r] / self.variables[c];
        }
        ok
    }
    fn has_exact_hessian(&self) -> bool {
        self.inner.has_exact_hessian()
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.inner.hessian_structure()
    }
    /// The inner Hessian with s_f sigma and s_r lambda_r, divided by d_i d_j.
    fn hessian_values(
        &mut self,
        x: &[f64],
        new_x: bool,
        obj_factor: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> bool {
        self.load(x);
        for ((l, ls), s) in self.lambda.iter_mut().zip(lambda).zip(&self.rows) {
            *l = ls * s;
        }
        let ok = self.inner.hessian_values(
            &self.x,
            new_x,
            obj_factor * self.objective,
            &self.lambda,
            values,
        );
        for (v, &(i, j)) in values.iter_mut().zip(&self.hessian_pairs) {
            *v /= self.variables[i] * self.variables[j];
        }
        ok
    }
}
