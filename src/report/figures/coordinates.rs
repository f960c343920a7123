//! Joint coordinates over time, one panel per generalised coordinate, one line per
//! criterion; units by kind (rad for angles, m for lengths).
use super::{panel_height, require, stacked_panels, FigureError, Panel};
use crate::report::model_data::CoordinateKind;
use crate::report::solution_file::SolutionFile;

const FIGURE: &str = "joint_coordinates";

/// The kind of coordinate `i` of a solution (an angle when the file does not say).
pub(crate) fn kind(s: &SolutionFile, i: usize) -> CoordinateKind {
    s.coordinate_kinds.get(i).copied().unwrap_or_default()
}

/// Checks that every solution has the first one's coordinates.
pub(crate) fn same_coordinates(
    figure: &str,
    solutions: &[SolutionFile],
) -> Result<(), FigureError> {
    let joints = &solutions[0].joints;
    for s in solutions {
        if s.joints != *joints {
            return Err(FigureError::field(
                figure,
                s,
                "joints",
                format!(
                    "are {:?}, the first solution's {:?} (compare solutions of one model)",
                    s.joints, joints
                ),
            ));
        }
    }
    Ok(())
}

/// The coordinates u_n,i (rad or m) over the node times t_n \[s\]: one panel per coordinate
/// (named by the solution file's `joints`), one line per solution.
pub fn joint_coordinates(solutions: &[SolutionFile]) -> Result<String, FigureError> {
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
        if s.u.len() != s.t.len() || s.u.iter().any(|r| r.len() != joints.len()) {
            return Err(FigureError::field(
                FIGURE,
                s,
                "u",
                format!("needs {} rows of {} coordinates", s.t.len(), joints.len()),
            ));
        }
    }
    let panels: Vec<Panel> = joints
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let unit = kind(&solutions[0], i).unit();
            Panel::over_time(
                format!("coordinate {} ({name})", i + 1),
                format!("{name} [{unit}]"),
                solutions
                    .iter()
                    .map(|s| {
                        let pts = s.t.iter().zip(&s.u).map(|(t, u)| (*t, u[i])).collect();
                        (s.criterion.clone(), pts)
                    })
                    .collect(),
            )
        })
        .collect();
    stacked_panels(
        FIGURE,
        "Joint coordinates",
        &panels,
        panel_height(panels.len()),
        solutions,
    )
}
