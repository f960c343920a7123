//! `--refine` of `dmocc solve` and `dmocc compare`: re-solves on grids of 2N, 4N, ... from
//! the interpolated solution and reports the sequence.
use super::exit;
use super::progress::Progress;
use dmocc::ocp::refine::{refine, RefineLevel, RefineOptions};
use dmocc::ocp::solve::OcpSolution;
use dmocc::scenario::Scenario;

/// A scenario refined: the finest grid's scenario, its solution and the levels.
pub type Refined = (Scenario, OcpSolution, Vec<RefineLevel>);

/// Refines `sol` of `s` until the objective changes by less than `rel_tol` and the quality
/// section is clean, printing one line per grid; Err holds the exit code (after a message).
pub fn refine_solution(
    s: &Scenario,
    sol: OcpSolution,
    rel_tol: f64,
    name: &str,
    quiet: bool,
) -> Result<Refined, u8> {
    if !(rel_tol.is_finite() && rel_tol > 0.0) {
        say_err!("error: --refine {rel_tol}: give a positive relative change, e.g. 1e-3");
        return Err(exit::USAGE);
    }
    let options = RefineOptions {
        rel_tol,
        ..Default::default()
    };
    let mut progress = Progress::new(name, quiet);
    let r = refine(&s.problem, sol, &s.options, &options, &mut |k, r| {
        progress.update(k, r)
    });
    progress.finish();
    let r = match r {
        Ok(r) => r,
        Err(e) => {
            say_err!("error: {}: refinement: {e}", s.file);
            return Err(exit::EVALUATION);
        }
    };
    for l in &r.levels {
        say!(
            "  refine: N = {:5}  {}  objective {:.10e}  balance {:.3} %  largest step {:.1} deg  {}",
            l.intervals,
            l.status,
            l.objective,
            100.0 * l.balance_rel,
            l.largest_step_deg,
            if l.resolved { "resolved" } else { "under-resolved" }
        );
    }
    if !r.converged {
        say_err!(
            "warning: {name}: refinement stopped before the objective settled (finest N = {})",
            r.problem.intervals
        );
    }
    let mut fine = s.clone();
    fine.problem = r.problem;
    Ok((fine, r.solution, r.levels))
}
