//! Grid refinement: re-solve on finer grids until the optimum stops moving and the
//! discretisation-quality section is clean.
//!
//! From a solution on N intervals, the problem is solved on 2N from the solution resampled
//! (joint angles linear in time, torques piecewise constant), and so on, until the
//! objective changes by less than [`RefineOptions::rel_tol`] from one grid to the next and
//! the finer solution counts as resolved, or [`RefineOptions::max_intervals`] is reached.
use super::iterate::Iterate;
use super::problem::OptimalControlProblem;
use super::solve::{solve_from_with, OcpSolution, SolveError, SolveOptions};
use crate::ipopt::IterationRecord;

/// When refinement stops.
#[derive(Clone, Debug, PartialEq)]
pub struct RefineOptions {
    /// Largest relative change of the objective between two grids. Default 1e-3.
    pub rel_tol: f64,
    /// The finest grid tried. Default 1600.
    pub max_intervals: usize,
}

impl Default for RefineOptions {
    fn default() -> Self {
        RefineOptions {
            rel_tol: 1e-3,
            max_intervals: 1600,
        }
    }
}

/// One grid of a refinement.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RefineLevel {
    /// N.
    pub intervals: usize,
    /// Ipopt's status on this grid.
    pub status: String,
    /// The objective.
    #[serde(with = "super::numbers::one")]
    pub objective: f64,
    /// The relative work-energy imbalance.
    #[serde(with = "super::numbers::one")]
    pub balance_rel: f64,
    /// The largest one-step rotation of a body \[deg\].
    #[serde(with = "super::numbers::one")]
    pub largest_step_deg: f64,
    /// Whether the quality section is clean.
    pub resolved: bool,
}

/// The sequence of grids and the finest solution.
#[derive(Clone, Debug)]
pub struct Refinement {
    /// Every grid, coarsest first.
    pub levels: Vec<RefineLevel>,
    /// The problem on the finest grid.
    pub problem: OptimalControlProblem,
    /// Its solution.
    pub solution: OcpSolution,
    /// Whether the stopping rule was met (false: `max_intervals` or a failed solve ended it).
    pub converged: bool,
}

/// `it` (on N intervals) on 2N intervals: u_{2k} = u_k, u_{2k+1} = (u_k + u_{k+1})/2,
/// tau_{2k} = tau_{2k+1} = tau_k.
pub fn doubled(problem: &OptimalControlProblem, it: &Iterate) -> Iterate {
    let mut u = Vec::with_capacity(2 * it.intervals() + 1);
    let mut tau = Vec::with_capacity(2 * it.intervals());
    for k in 0..it.intervals() {
        u.push(it.u[k].clone());
        u.push(
            it.u[k]
                .iter()
                .zip(&it.u[k + 1])
                .map(|(a, b)| 0.5 * (a + b))
                .collect(),
        );
        tau.push(it.tau[k].clone());
        tau.push(it.tau[k].clone());
    }
    u.push(it.u[it.intervals()].clone());
    Iterate::new(problem, u, tau)
}

fn level(intervals: usize, s: &OcpSolution) -> RefineLevel {
    RefineLevel {
        intervals,
        status: s.status.to_string(),
        objective: s.objective,
        balance_rel: s.quality.balance_rel,
        largest_step_deg: s
            .quality
            .max_body_rotation_deg
            .iter()
            .copied()
            .fold(0.0, f64::max),
        resolved: s.quality.resolved,
    }
}

/// Refines `solution` of `problem` (see the module docs); each grid is one start from the
/// coarser solution, with `options`' settings and transcription.
pub fn refine(
    problem: &OptimalControlProblem,
    solution: OcpSolution,
    options: &SolveOptions,
    refine: &RefineOptions,
    progress: &mut dyn FnMut(usize, &IterationRecord) -> bool,
) -> Result<Refinement, SolveError> {
    let mut levels = vec![level(problem.intervals, &solution)];
    let mut current = (problem.clone(), solution);
    loop {
        let (p, s) = &current;
        let previous = levels.last().expect("one level").clone();
        if levels.len() > 1 {
            let before = &levels[levels.len() - 2];
            let change = (previous.objective - before.objective).abs()
                / previous.objective.abs().max(f64::MIN_POSITIVE);
            if change < refine.rel_tol && previous.resolved {
                return Ok(Refinement {
                    levels,
                    problem: current.0,
                    solution: current.1,
                    converged: true,
                });
            }
        }
        let finer = 2 * p.intervals;
        if finer > refine.max_intervals || !s.status.is_success() {
            return Ok(Refinement {
                levels,
                problem: current.0,
                solution: current.1,
                converged: false,
            });
        }
        let mut fine_problem = p.clone();
        fine_problem.intervals = finer;
        let start = doubled(&fine_problem, &s.trajectory);
        let sol = solve_from_with(
            &fine_problem,
            &start,
            &options.settings,
            options.transcription,
            &mut |r| progress(finer, r),
        )?;
        levels.push(level(finer, &sol));
        current = (fine_problem, sol);
    }
}
