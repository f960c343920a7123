//! Joint torques over time, one panel per joint, one line per criterion (the paper's
//! Figure 4).
use super::coordinates::{kind, same_coordinates};
use super::{panel_height, require, stacked_panels, FigureError, Panel};
use crate::report::solution_file::SolutionFile;

const FIGURE: &str = "joint_torques";

/// Joint torques tau \[N m\] (forces f \[N\] of translational coordinates) over time t
/// \[s\], one panel per coordinate (named by the solution file's `joints`), one line per
/// solution. The torques are constant on each interval
/// \[t_n, t_{n+1}\] and drawn as steps.
pub fn joint_torques(solutions: &[SolutionFile]) -> Result<String, FigureError> {
    require(FIGURE, solutions)?;
    same_coordinates(FIGURE, solutions)?;
    let joints = &solutions[0].joints;
    if joints.is_empty() {
        return Err(FigureError::field(
            FIGURE,
            &solutions[0],
            "joints",
            "is empty (the model has no degree of freedom)".into(),
        ));
    }
    for s in solutions {
        if s.tau.is_empty()
            || s.t.len() != s.tau.len() + 1
            || s.tau.iter().any(|r| r.len() != joints.len())
        {
            return Err(FigureError::field(
                FIGURE,
                s,
                "tau",
                format!(
                    "needs {} rows (one per interval of t)",
                    s.t.len().saturating_sub(1)
                ),
            ));
        }
    }
    let panels: Vec<Panel> = joints
        .iter()
        .enumerate()
        .map(|(j, name)| Panel {
            title: format!("coordinate {} ({name})", j + 1),
            x_desc: "t [s]".into(),
            y_desc: format!(
                "{}_{name} [{}]",
                kind(&solutions[0], j).force_symbol(),
                kind(&solutions[0], j).force_unit()
            ),
            log_y: false,
            x_integer: false,
            thresholds: Vec::new(),
            series: solutions
                .iter()
                .map(|s| {
                    let pts = s
                        .tau
                        .iter()
                        .enumerate()
                        .flat_map(|(n, row)| [(s.t[n], row[j]), (s.t[n + 1], row[j])])
                        .collect();
                    (s.criterion.clone(), pts)
                })
                .collect(),
        })
        .collect();
    stacked_panels(
        FIGURE,
        "Joint torques",
        &panels,
        panel_height(panels.len()),
        solutions,
    )
}
