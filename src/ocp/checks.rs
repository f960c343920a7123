//! Checks of a trajectory against the problem: the residuals the CI asserts.
use super::iterate::Iterate;
use super::transcription::Transcription;
use serde::{Deserialize, Serialize};

/// How well a trajectory satisfies the problem's constraints.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Residuals {
    /// max |DEL residual| over n = 1..N-1 and every joint \[N m s\].
    #[serde(with = "super::numbers::one")]
    pub del_max: f64,
    /// max |pi_0 - given| \[N m s\] (0 when pi_0 is free).
    #[serde(with = "super::numbers::one")]
    pub initial_momentum: f64,
    /// max |pi_N - given| \[N m s\] (0 when pi_N is free).
    #[serde(with = "super::numbers::one")]
    pub final_momentum: f64,
    /// Distance of the target point from the target \[m\] (or max |u_N - given| \[rad\]).
    #[serde(with = "super::numbers::one")]
    pub target: f64,
    /// Largest bound violation of angles \[rad\] and torques \[N m\] (0: bounds hold).
    #[serde(with = "super::numbers::one")]
    pub bound_violation: f64,
    /// max |g(q_n)| over all nodes.
    #[serde(with = "super::numbers::one")]
    pub holonomic: f64,
    /// Largest violation of the workspace (path) constraints \[m\] (0: they hold).
    #[serde(default, with = "super::numbers::one")]
    pub path: f64,
}

/// The residuals of `it` for the problem of `nlp`.
pub fn residuals(nlp: &Transcription, it: &Iterate) -> Residuals {
    let g = nlp.constraint_residuals(it);
    let mut r = Residuals {
        del_max: 0.0,
        initial_momentum: 0.0,
        final_momentum: 0.0,
        target: 0.0,
        bound_violation: 0.0,
        holonomic: 0.0,
        path: nlp.path_violation(it),
    };
    for (first, count, kind) in nlp.row_groups() {
        let rows = &g[first..first + count];
        let amax = rows.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        match kind {
            "del" => r.del_max = r.del_max.max(amax),
            "initial_momentum" => r.initial_momentum = amax,
            "final_momentum" => r.final_momentum = amax,
            "path" | "step" | "rotation_step" | "custom" => {}
            "target_bound" => {
                // The orientation's trace row: its violation adds to the target residual.
                let lower = super::problem::ORIENTATION_TRACE_LOWER;
                let v = rows.iter().fold(0.0f64, |a, t| a.max(lower - t));
                r.target = r.target.hypot(v.max(0.0));
            }
            _ => r.target = rows.iter().map(|v| v * v).sum::<f64>().sqrt(),
        }
    }
    let p = nlp.problem();
    let viol = |v: f64, (lo, hi): (f64, f64)| (lo - v).max(v - hi).max(0.0);
    for un in &it.u {
        for (v, b) in un.iter().zip(&p.joint_bounds) {
            r.bound_violation = r.bound_violation.max(viol(*v, *b));
        }
    }
    for tn in &it.tau {
        for (v, b) in tn.iter().zip(&p.torque_bounds) {
            r.bound_violation = r.bound_violation.max(viol(*v, *b));
        }
    }
    for node in &it.nodes {
        let gq = p.system.constraint_values(node.q.as_slice());
        r.holonomic = r
            .holonomic
            .max(gq.iter().fold(0.0f64, |a, v| a.max(v.abs())));
    }
    r
}

/// The residuals of `it` in the rows of the transcription `kind` solves.
pub fn residuals_in(
    problem: &super::problem::OptimalControlProblem,
    kind: super::solve::TranscriptionKind,
    it: &Iterate,
) -> Result<Residuals, super::problem::ProblemError> {
    match kind {
        super::solve::TranscriptionKind::Reduced => {
            let nlp = Transcription::new(problem.clone(), it)?;
            Ok(residuals(&nlp, it))
        }
        super::solve::TranscriptionKind::Redundant => {
            let nlp = super::redundant::RedundantTranscription::new(problem.clone(), it)?;
            Ok(nlp.residuals(it))
        }
        // The same problem as the reduced one: its residuals are the reduced rows'.
        super::solve::TranscriptionKind::Multipliers => {
            let nlp = Transcription::new(problem.clone(), it)?;
            Ok(residuals(&nlp, it))
        }
    }
}
