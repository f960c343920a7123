//! A muscle-driven DMOCC problem: a torque problem whose joint torques are the net torques
//! of a muscle set (plus optional reserves), with muscle criteria.
use crate::actuation::MuscleSet;
use crate::ocp::problem::{OptimalControlProblem, ProblemError};

/// Which muscle quantity a muscle criterion sums.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MuscleQuantity {
    /// Excitations e_{n,m} (piecewise constant per interval): `min_excitation`.
    Excitation,
    /// Activations at the interval midpoints a_{n+1/2,m}: `min_activation`.
    Activation,
}

/// J = dt sum_n sum_m w_m |y_{n,m}|^p with y the excitations or the midpoint activations.
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleTerm {
    /// What is summed.
    pub quantity: MuscleQuantity,
    /// The term's weight in the criterion.
    pub weight: f64,
    /// The exponent p (2 by default; Crowninshield and Brand 1981 use 3).
    pub exponent: f64,
    /// Per-muscle weights w_m (empty: all 1).
    pub muscle_weights: Vec<f64>,
}

impl MuscleTerm {
    /// A term of weight 1, exponent 2, all muscle weights 1.
    pub fn new(quantity: MuscleQuantity) -> Self {
        MuscleTerm {
            quantity,
            weight: 1.0,
            exponent: 2.0,
            muscle_weights: Vec::new(),
        }
    }

    /// The criterion name: `min_excitation` or `min_activation`.
    pub fn name(&self) -> &'static str {
        match self.quantity {
            MuscleQuantity::Excitation => "min_excitation",
            MuscleQuantity::Activation => "min_activation",
        }
    }

    /// w_m (1 when not given).
    pub fn muscle_weight(&self, m: usize) -> f64 {
        self.muscle_weights.get(m).copied().unwrap_or(1.0)
    }
}

/// Reserve torques rho_n in [-bound, bound], added to the muscles' net torque and penalised
/// by weight dt sum_n |rho_n|^2 (OpenSim Moco's reserve actuators).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reserves {
    /// Bound b \[N m\].
    pub bound: f64,
    /// Penalty weight w \[1/(N^2 m^2 s)\].
    pub weight: f64,
}

/// A muscle-driven problem.
#[derive(Clone, Debug)]
pub struct MuscleDrivenProblem {
    /// The skeleton's problem; its criterion holds the torque and kinematic terms (on the
    /// net torques, which are variables tied to the muscles by equality rows), its torque
    /// bounds are not used.
    pub base: OptimalControlProblem,
    /// The muscles.
    pub muscles: MuscleSet,
    /// The muscle criteria, added to the base criterion.
    pub muscle_terms: Vec<MuscleTerm>,
    /// Bounds of the excitations e_n (default [0.01, 1]).
    pub excitation_bounds: (f64, f64),
    /// Bounds of the activations a_n (default [0.01, 1]).
    pub activation_bounds: (f64, f64),
    /// Reserve torques, if any.
    pub reserves: Option<Reserves>,
}

impl MuscleDrivenProblem {
    /// The criterion's name: the base terms' and the muscle terms', `w*name` joined by `+`
    /// unless there is one term of weight 1.
    pub fn criterion_name(&self) -> String {
        let mut parts: Vec<(f64, String)> = self
            .base
            .criterion
            .terms
            .iter()
            .filter(|(w, _)| *w != 0.0)
            .map(|(w, t)| (*w, t.name()))
            .collect();
        for t in &self.muscle_terms {
            let mut name = t.name().to_string();
            if t.exponent != 2.0 {
                name = format!("{name}^{}", t.exponent);
            }
            parts.push((t.weight, name));
        }
        if parts.len() == 1 && parts[0].0 == 1.0 {
            return parts.remove(0).1;
        }
        parts
            .iter()
            .map(|(w, n)| format!("{w}*{n}"))
            .collect::<Vec<_>>()
            .join("+")
    }

    /// Checks dimensions and ranges (besides the base problem's checks).
    pub fn validate(&self) -> Result<(), ProblemError> {
        let d = self.base.dofs();
        if self.muscles.dofs != d {
            return Err(ProblemError::Invalid(format!(
                "the muscle set is written for {} coordinates, the model has {d}",
                self.muscles.dofs
            )));
        }
        if self.muscles.is_empty() {
            return Err(ProblemError::Invalid("the muscle set is empty".into()));
        }
        for (what, (lo, hi)) in [
            ("excitation", self.excitation_bounds),
            ("activation", self.activation_bounds),
        ] {
            if !(0.0..=1.0).contains(&lo) || !(0.0..=1.0).contains(&hi) || lo > hi {
                return Err(ProblemError::Invalid(format!(
                    "{what} bounds [{lo}, {hi}] must satisfy 0 <= lower <= upper <= 1"
                )));
            }
        }
        for t in &self.muscle_terms {
            if !(t.exponent >= 1.0 && t.exponent.is_finite() && t.weight.is_finite()) {
                return Err(ProblemError::Invalid(format!(
                    "{}: exponent {} must be at least 1 and the weight finite",
                    t.name(),
                    t.exponent
                )));
            }
        }
        if self.muscle_terms.is_empty() && self.base.criterion.terms.iter().all(|(w, _)| *w == 0.0)
        {
            return Err(ProblemError::Invalid("the criterion has no terms".into()));
        }
        Ok(())
    }
}
