//! Safe binding to Ipopt's C interface (placeholder trait until the binding lands).
#![allow(missing_docs)]
pub trait Problem {
    fn num_variables(&self) -> usize;
    fn num_constraints(&self) -> usize;
    fn variable_bounds(&self, x_l: &mut [f64], x_u: &mut [f64]);
    fn constraint_bounds(&self, g_l: &mut [f64], g_u: &mut [f64]);
    fn initial_point(&self, x: &mut [f64]);
    fn initial_multipliers(&self, _lambda: &mut [f64], _z_l: &mut [f64], _z_u: &mut [f64]) -> bool {
        false
    }
    fn objective(&mut self, x: &[f64], new_x: bool) -> Option<f64>;
    fn objective_gradient(&mut self, x: &[f64], new_x: bool, grad: &mut [f64]) -> bool;
    fn constraints(&mut self, x: &[f64], new_x: bool, g: &mut [f64]) -> bool;
    fn jacobian_structure(&self) -> Vec<(usize, usize)>;
    fn jacobian_values(&mut self, x: &[f64], new_x: bool, values: &mut [f64]) -> bool;
    fn has_exact_hessian(&self) -> bool {
        true
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    fn hessian_values(
        &mut self,
        _x: &[f64],
        _new_x: bool,
        _obj_factor: f64,
        _lambda: &[f64],
        _values: &mut [f64],
    ) -> bool {
        false
    }
    fn scaling(&self) -> Option<Scaling> {
        None
    }
}
pub struct Scaling {
    pub objective: f64,
    pub variables: Option<Vec<f64>>,
    pub constraints: Option<Vec<f64>>,
}
