//! Ipopt's convergence history: objective, primal and dual infeasibility per iteration.
use super::{require, stacked_panels, FigureError, Panel};
use crate::report::solution_file::{HistoryRow, SolutionFile};

const FIGURE: &str = "convergence";

/// Three panels with logarithmic y axes over the Ipopt iteration: the objective (as Ipopt
/// reports it, i.e. scaled; non-positive values left out), the primal infeasibility
/// inf_pr and the dual infeasibility inf_du, one line per solution (its best start).
pub fn convergence(solutions: &[SolutionFile]) -> Result<String, FigureError> {
    require(FIGURE, solutions)?;
    for s in solutions {
        if s.history.is_empty() {
            return Err(FigureError::field(FIGURE, s, "history", "is empty".into()));
        }
    }
    let panel = |title: &str, y: &str, f: fn(&HistoryRow) -> f64| Panel {
        title: title.into(),
        x_desc: "Ipopt iteration".into(),
        y_desc: y.into(),
        log_y: true,
        x_integer: true,
        thresholds: Vec::new(),
        series: solutions
            .iter()
            .map(|s| {
                let pts = s.history.iter().map(|r| (r.iteration as f64, f(r)));
                (s.criterion.clone(), pts.collect())
            })
            .collect(),
    };
    let panels = vec![
        panel(
            "objective (scaled, as Ipopt reports it)",
            "objective [-]",
            |r| r.objective,
        ),
        panel("primal infeasibility", "inf_pr [-]", |r| r.inf_pr),
        panel("dual infeasibility", "inf_du [-]", |r| r.inf_du),
    ];
    stacked_panels(FIGURE, "Ipopt convergence", &panels, 280, solutions)
}
