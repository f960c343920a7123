//! Figures of muscle-driven solutions: excitations, activations, muscle forces, normalised
//! fibre lengths and velocities, one panel per muscle, one line per solution (solutions
//! without muscle fields are left out).
use super::{stacked_panels, FigureError, Panel};
use crate::report::solution_file::SolutionFile;

/// Which muscle quantity a figure shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MuscleSeries {
    /// e_n per interval (steps).
    Excitation,
    /// a_n at the nodes.
    Activation,
    /// F_m at the interval midpoints \[N\].
    Force,
    /// l~ at the midpoints (against \[0.2, 1.8\]).
    FibreLength,
    /// v~ at the midpoints (against \[-1, 1\]).
    FibreVelocity,
}

impl MuscleSeries {
    /// Every figure, in report order.
    pub const ALL: [MuscleSeries; 5] = [
        MuscleSeries::Excitation,
        MuscleSeries::Activation,
        MuscleSeries::Force,
        MuscleSeries::FibreLength,
        MuscleSeries::FibreVelocity,
    ];

    /// File stem of the figure.
    pub fn figure(self) -> &'static str {
        match self {
            MuscleSeries::Excitation => "muscle_excitations",
            MuscleSeries::Activation => "muscle_activations",
            MuscleSeries::Force => "muscle_forces",
            MuscleSeries::FibreLength => "muscle_fibre_lengths",
            MuscleSeries::FibreVelocity => "muscle_fibre_velocities",
        }
    }

    fn title(self) -> &'static str {
        match self {
            MuscleSeries::Excitation => "Excitations e (piecewise constant)",
            MuscleSeries::Activation => "Activations a at the nodes",
            MuscleSeries::Force => "Muscle forces F at the interval midpoints",
            MuscleSeries::FibreLength => {
                "Normalised fibre lengths l~ at the midpoints (valid range [0.2, 1.8])"
            }
            MuscleSeries::FibreVelocity => {
                "Normalised fibre velocities v~ at the midpoints (valid range [-1, 1])"
            }
        }
    }

    fn unit(self) -> &'static str {
        match self {
            MuscleSeries::Excitation => "e [-]",
            MuscleSeries::Activation => "a [-]",
            MuscleSeries::Force => "F [N]",
            MuscleSeries::FibreLength => "l~ [-]",
            MuscleSeries::FibreVelocity => "v~ [-]",
        }
    }

    /// The points of muscle m of a solution, or None without muscle fields.
    fn points(self, s: &SolutionFile, m: usize) -> Option<Vec<(f64, f64)>> {
        let mid = |rows: &Vec<Vec<f64>>| -> Vec<(f64, f64)> {
            rows.iter()
                .enumerate()
                .filter_map(|(n, r)| Some((0.5 * (s.t.get(n)? + s.t.get(n + 1)?), *r.get(m)?)))
                .collect()
        };
        Some(match self {
            MuscleSeries::Excitation => {
                s.e.as_ref()?
                    .iter()
                    .enumerate()
                    .filter_map(|(n, r)| {
                        Some([(*s.t.get(n)?, *r.get(m)?), (*s.t.get(n + 1)?, *r.get(m)?)])
                    })
                    .flatten()
                    .collect()
            }
            MuscleSeries::Activation => {
                s.a.as_ref()?
                    .iter()
                    .enumerate()
                    .filter_map(|(n, r)| Some((*s.t.get(n)?, *r.get(m)?)))
                    .collect()
            }
            MuscleSeries::Force => mid(s.muscle_force.as_ref()?),
            MuscleSeries::FibreLength => mid(s.norm_fibre_length.as_ref()?),
            MuscleSeries::FibreVelocity => mid(s.norm_fibre_velocity.as_ref()?),
        })
    }
}

/// One figure of a muscle quantity: a panel per muscle (named by the first muscle-driven
/// solution's `muscles`), a line per muscle-driven solution. None when no solution has
/// muscles.
pub fn muscle_figure(
    which: MuscleSeries,
    solutions: &[SolutionFile],
) -> Result<Option<String>, FigureError> {
    let with: Vec<SolutionFile> = solutions
        .iter()
        .filter(|s| s.muscles.is_some())
        .cloned()
        .collect();
    let Some(names) = with.first().and_then(|s| s.muscles.clone()) else {
        return Ok(None);
    };
    let mut panels = Vec::new();
    for (m, name) in names.iter().enumerate() {
        let mut series = Vec::new();
        for s in &with {
            let pts = which.points(s, m).ok_or_else(|| {
                FigureError::field(
                    which.figure(),
                    s,
                    which.figure(),
                    "the muscle fields are incomplete".into(),
                )
            })?;
            series.push((s.criterion.clone(), pts));
        }
        panels.push(Panel {
            title: name.clone(),
            x_desc: "t [s]".into(),
            y_desc: which.unit().into(),
            log_y: false,
            x_integer: false,
            series,
            // The ranges the normalised fibre states should keep.
            thresholds: match which {
                MuscleSeries::FibreLength => vec![(0.2, "0.2".into()), (1.8, "1.8".into())],
                MuscleSeries::FibreVelocity => vec![(-1.0, "-1".into()), (1.0, "1".into())],
                _ => Vec::new(),
            },
        });
    }
    stacked_panels(which.figure(), which.title(), &panels, 220, &with).map(Some)
}

/// Every muscle figure as (file stem, SVG); empty when no solution has muscles.
pub fn muscle_figures(solutions: &[SolutionFile]) -> Result<Vec<(String, String)>, FigureError> {
    let mut out = Vec::new();
    for which in MuscleSeries::ALL {
        if let Some(svg) = muscle_figure(which, solutions)? {
            out.push((which.figure().to_string(), svg));
        }
    }
    Ok(out)
}
