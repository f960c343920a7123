//! The discretisation-quality figures, drawn from the solution file's `quality` section:
//! the discrete work-energy balance over time, and the per-step changes of the joint
//! coordinates and of the body orientations against their warning thresholds.
use super::coordinates::kind;
use super::{panel_height, require, stacked_panels, FigureError, Panel};
use crate::report::model_data::{CoordinateKind, Quality};
use crate::report::solution_file::SolutionFile;

const BALANCE: &str = "quality_balance";
const STEPS: &str = "quality_steps";

/// Warning threshold of the per-step rotation of a body \[deg\] (issue 11's example: any body
/// turning more than 30 deg in one step is under-resolved).
pub const BODY_ROTATION_WARNING_DEG: f64 = 30.0;

fn quality<'a>(figure: &str, s: &'a SolutionFile) -> Result<&'a Quality, FigureError> {
    s.quality.as_ref().ok_or_else(|| {
        FigureError::field(
            figure,
            s,
            "quality",
            "is missing (the solver that wrote the file has no discretisation-quality section)"
                .into(),
        )
    })
}

/// Three panels over the node times t_n \[s\]: the energy change E_n - E_0, the cumulative
/// work W_n of torques and dampers, and the balance E_n - E_0 - W_n \[J\] (zero for a
/// resolved discrete motion), one line per solution.
pub fn quality_balance(solutions: &[SolutionFile]) -> Result<String, FigureError> {
    require(BALANCE, solutions)?;
    for s in solutions {
        let q = quality(BALANCE, s)?;
        for (field, v) in [("quality.energy", &q.energy), ("quality.work", &q.work)] {
            if v.len() != s.t.len() {
                return Err(FigureError::field(
                    BALANCE,
                    s,
                    field,
                    format!("has {} entries, t has {}", v.len(), s.t.len()),
                ));
            }
        }
    }
    let series = |f: &dyn Fn(&Quality, usize) -> f64| -> Vec<(String, Vec<(f64, f64)>)> {
        solutions
            .iter()
            .map(|s| {
                let q = s.quality.as_ref().expect("checked");
                let pts = (0..s.t.len()).map(|n| (s.t[n], f(q, n))).collect();
                (s.criterion.clone(), pts)
            })
            .collect()
    };
    let panels = vec![
        Panel::over_time(
            "energy change".into(),
            "E_n - E_0 [J]".into(),
            series(&|q, n| q.energy[n] - q.energy[0]),
        ),
        Panel::over_time(
            "cumulative work of torques and dampers".into(),
            "W_n [J]".into(),
            series(&|q, n| q.work[n]),
        ),
        Panel::over_time(
            "work-energy balance (zero when resolved)".into(),
            "E_n - E_0 - W_n [J]".into(),
            series(&|q, n| q.energy[n] - q.energy[0] - q.work[n]),
        ),
    ];
    stacked_panels(
        BALANCE,
        "Discrete work-energy balance",
        &panels,
        260,
        solutions,
    )
}

/// The per-step change of every coordinate (deg for angles, m for lengths, the largest
/// over the coordinates of each kind) and of every body's orientation (the largest over
/// the bodies) over the step's start time \[s\], with the warning thresholds as dashed
/// lines: the per-step bound when one is in force, and
/// [`BODY_ROTATION_WARNING_DEG`].
pub fn quality_steps(solutions: &[SolutionFile]) -> Result<String, FigureError> {
    require(STEPS, solutions)?;
    let n_steps = |s: &SolutionFile| s.t.len().saturating_sub(1);
    for s in solutions {
        let q = quality(STEPS, s)?;
        if q.joint_step.len() != n_steps(s) {
            return Err(FigureError::field(
                STEPS,
                s,
                "quality.joint_step",
                format!("has {} rows, N = {}", q.joint_step.len(), n_steps(s)),
            ));
        }
        if q.body_rotation_deg.len() != n_steps(s) {
            return Err(FigureError::field(
                STEPS,
                s,
                "quality.body_rotation_deg",
                format!("has {} rows, N = {}", q.body_rotation_deg.len(), n_steps(s)),
            ));
        }
    }
    let largest = |s: &SolutionFile, which: CoordinateKind| -> Vec<(f64, f64)> {
        let q = s.quality.as_ref().expect("checked");
        q.joint_step
            .iter()
            .enumerate()
            .map(|(n, row)| {
                let m = row
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| kind(s, *i) == which)
                    .map(|(_, v)| *v)
                    .fold(0.0, f64::max);
                let m = if which == CoordinateKind::Angle {
                    m.to_degrees()
                } else {
                    m
                };
                (s.t[n], m)
            })
            .collect()
    };
    let has = |which: CoordinateKind| {
        solutions
            .iter()
            .any(|s| (0..s.joints.len()).any(|i| kind(s, i) == which))
    };
    let bound = solutions
        .iter()
        .filter_map(|s| s.quality.as_ref().and_then(|q| q.step_bound_deg))
        .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.min(v))));
    let mut panels = Vec::new();
    if has(CoordinateKind::Angle) {
        let mut p = Panel::over_time(
            "largest per-step change of an angle".into(),
            "max_i |u_{n+1,i} - u_{n,i}| [deg]".into(),
            solutions
                .iter()
                .map(|s| (s.criterion.clone(), largest(s, CoordinateKind::Angle)))
                .collect(),
        );
        if let Some(b) = bound {
            p.thresholds.push((b, format!("per-step bound {b} deg")));
        }
        panels.push(p);
    }
    if has(CoordinateKind::Length) {
        panels.push(Panel::over_time(
            "largest per-step change of a length".into(),
            "max_i |u_{n+1,i} - u_{n,i}| [m]".into(),
            solutions
                .iter()
                .map(|s| (s.criterion.clone(), largest(s, CoordinateKind::Length)))
                .collect(),
        ));
    }
    let mut p = Panel::over_time(
        "largest per-step rotation of a body".into(),
        "max_k rotation [deg]".into(),
        solutions
            .iter()
            .map(|s| {
                let q = s.quality.as_ref().expect("checked");
                let pts = q
                    .body_rotation_deg
                    .iter()
                    .enumerate()
                    .map(|(n, row)| (s.t[n], row.iter().copied().fold(0.0, f64::max)))
                    .collect();
                (s.criterion.clone(), pts)
            })
            .collect(),
    );
    p.thresholds.push((
        BODY_ROTATION_WARNING_DEG,
        format!("warning: {BODY_ROTATION_WARNING_DEG} deg per step"),
    ));
    panels.push(p);
    stacked_panels(
        STEPS,
        "Per-step changes of coordinates and orientations",
        &panels,
        panel_height(panels.len()),
        solutions,
    )
}
