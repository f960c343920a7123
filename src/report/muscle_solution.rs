//! The muscle fields of a solution file (muscle-driven problems).
use super::solution_file::SolutionFile;
use crate::ocp::muscle_driven::{MuscleDrivenProblem, MuscleSolution};

impl SolutionFile {
    /// Adds the muscle fields: names, a, e, muscle forces, reserves (when on), normalised
    /// fibre lengths and velocities at the midpoints, the muscle criteria's values and the
    /// muscle rows' residuals.
    pub fn with_muscles(mut self, problem: &MuscleDrivenProblem, sol: &MuscleSolution) -> Self {
        let per = |f: &dyn Fn(&crate::actuation::MidpointState) -> f64| -> Vec<Vec<f64>> {
            sol.midpoints
                .iter()
                .map(|row| row.iter().map(f).collect())
                .collect()
        };
        self.muscles = Some(problem.muscles.names());
        self.a = Some(sol.state.a.clone());
        self.e = Some(sol.state.e.clone());
        self.muscle_force = Some(per(&|s| s.force));
        self.norm_fibre_length = Some(per(&|s| s.fibre.length));
        self.norm_fibre_velocity = Some(per(&|s| s.fibre.velocity));
        self.reserve = problem.reserves.map(|_| sol.state.rho.clone());
        let dt = problem.base.dt();
        for q in [
            crate::ocp::muscle_driven::MuscleQuantity::Excitation,
            crate::ocp::muscle_driven::MuscleQuantity::Activation,
        ] {
            let t = crate::ocp::muscle_driven::MuscleTerm::new(q);
            self.criteria
                .insert(t.name().to_string(), t.value(dt, &sol.state));
        }
        self.muscle_residuals = Some(
            sol.residuals
                .iter()
                .filter(|(k, _)| {
                    ["torque", "activation", "initial_activation"].contains(&k.as_str())
                })
                .cloned()
                .collect(),
        );
        self
    }
}
