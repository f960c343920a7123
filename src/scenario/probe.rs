//! `[solver.options]` checked against Ipopt itself before anything is solved: Ipopt knows
//! its options (names, types, ranges), so each one is handed to it on a one-variable
//! problem (min x^2, stopped after iteration 0), where an unknown name or a value of the
//! wrong type or range is refused exactly as it would be in the real solve. What Ipopt
//! prints about a rejected option is captured (nothing reaches stdout) and its first line
//! is the error's `reason`.
use crate::ipopt::{Error, OptionValue, Problem, Settings, Solver};

/// min x^2 over one unbounded variable, without constraints.
struct Probe;

impl Problem for Probe {
    fn num_variables(&self) -> usize {
        1
    }
    fn num_constraints(&self) -> usize {
        0
    }
    fn variable_bounds(&self, lo: &mut [f64], hi: &mut [f64]) {
        lo[0] = f64::NEG_INFINITY;
        hi[0] = f64::INFINITY;
    }
    fn constraint_bounds(&self, _: &mut [f64], _: &mut [f64]) {}
    fn initial_point(&self, x: &mut [f64]) {
        x[0] = 1.0;
    }
    fn objective(&mut self, x: &[f64], _: bool) -> Option<f64> {
        Some(x[0] * x[0])
    }
    fn objective_gradient(&mut self, x: &[f64], _: bool, g: &mut [f64]) -> bool {
        g[0] = 2.0 * x[0];
        true
    }
    fn constraints(&mut self, _: &[f64], _: bool, _: &mut [f64]) -> bool {
        true
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    fn jacobian_values(&mut self, _: &[f64], _: bool, _: &mut [f64]) -> bool {
        true
    }
    fn has_exact_hessian(&self) -> bool {
        false
    }
}

/// Hands each option to Ipopt on the probe problem and returns them as Ipopt takes them:
/// an integer given for a numeric option (`mu_init = 1`) becomes a number. The first
/// option Ipopt rejects is the error ([`Error::InvalidOption`] names it).
pub fn probe_options(
    options: &[(String, OptionValue)],
) -> Result<Vec<(String, OptionValue)>, Error> {
    let mut taken = Vec::with_capacity(options.len());
    for (name, value) in options {
        let value = match (probe(name, value), value) {
            (Ok(()), _) => value.clone(),
            (Err(_), OptionValue::Int(i))
                if probe(name, &OptionValue::Num(f64::from(*i))).is_ok() =>
            {
                OptionValue::Num(f64::from(*i))
            }
            (Err(e), _) => return Err(e),
        };
        taken.push((name.clone(), value));
    }
    Ok(taken)
}

/// One option on the probe problem, silent and stopped at iteration 0.
fn probe(name: &str, value: &OptionValue) -> Result<(), Error> {
    let settings = Settings::default()
        .with_option(name, value.clone())
        .with_option("print_level", OptionValue::Int(0))
        .with_option("max_iter", OptionValue::Int(0));
    // Ipopt prints why it rejects an option on stdout: captured into the error instead.
    match Solver::new(settings)
        .capturing_option_messages()
        .solve(&mut Probe)
    {
        Err(e @ (Error::InvalidOption { .. } | Error::InvalidSettings { .. })) => Err(e),
        _ => Ok(()),
    }
}
