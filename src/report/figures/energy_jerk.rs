//! Kinetic energy and fingertip jerk magnitude over time, one line per criterion (the
//! paper's Figure 5).
use super::{require, stacked_panels, FigureError, Panel};
use crate::report::solution_file::SolutionFile;

const FIGURE: &str = "energy_jerk";

/// Two panels: the kinetic energy \[J\] at every node over t \[s\], and the fingertip jerk
/// magnitude |j| \[m/s^3\] over the centre times of the third differences (`jerk_t`), on a
/// logarithmic axis (the criteria's jerks differ by orders of magnitude; zero values, e.g.
/// at rest, are left out).
pub fn energy_and_jerk(solutions: &[SolutionFile]) -> Result<String, FigureError> {
    require(FIGURE, solutions)?;
    for s in solutions {
        if s.kinetic_energy.len() != s.t.len() {
            return Err(FigureError::field(
                FIGURE,
                s,
                "kinetic_energy",
                format!(
                    "has {} entries, t has {}",
                    s.kinetic_energy.len(),
                    s.t.len()
                ),
            ));
        }
        if s.jerk.is_empty() || s.jerk.len() != s.jerk_t.len() {
            return Err(FigureError::field(
                FIGURE,
                s,
                "jerk",
                format!(
                    "has {} entries, jerk_t {} (both must be non-empty and equal)",
                    s.jerk.len(),
                    s.jerk_t.len()
                ),
            ));
        }
    }
    let panels = vec![
        Panel {
            title: "kinetic energy".into(),
            x_desc: "t [s]".into(),
            y_desc: "T [J]".into(),
            log_y: false,
            x_integer: false,
            thresholds: Vec::new(),
            series: solutions
                .iter()
                .map(|s| {
                    let pts = s.t.iter().copied().zip(s.kinetic_energy.iter().copied());
                    (s.criterion.clone(), pts.collect())
                })
                .collect(),
        },
        Panel {
            title: "fingertip jerk magnitude (log scale)".into(),
            x_desc: "t [s]".into(),
            y_desc: "|jerk| [m/s^3]".into(),
            log_y: true,
            x_integer: false,
            thresholds: Vec::new(),
            series: solutions
                .iter()
                .map(|s| {
                    let pts = s.jerk_t.iter().copied().zip(s.jerk.iter().copied());
                    (s.criterion.clone(), pts.collect())
                })
                .collect(),
        },
    ];
    stacked_panels(
        FIGURE,
        "Kinetic energy and fingertip jerk",
        &panels,
        340,
        solutions,
    )
}
