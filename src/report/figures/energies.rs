//! Energies over time: kinetic, potential (gravity and springs) and total, one line per
//! criterion.
use super::{require, stacked_panels, FigureError, Panel};
use crate::report::solution_file::SolutionFile;

const FIGURE: &str = "energies";

/// Three panels over the node times t_n \[s\]: the kinetic energy
/// T_n = 1/2 pi_n^T (P^T M P)^{-1} pi_n, the potential energy V_n = V(F(u_n)) + V_s(u_n)
/// and the total E_n = T_n + V_n \[J\], one line per solution. (The work of the torques is
/// in the discretisation-quality figure.)
pub fn energies(solutions: &[SolutionFile]) -> Result<String, FigureError> {
    require(FIGURE, solutions)?;
    for s in solutions {
        for (field, v) in [
            ("kinetic_energy", &s.kinetic_energy),
            ("potential_energy", &s.potential_energy),
        ] {
            if v.len() != s.t.len() {
                return Err(FigureError::field(
                    FIGURE,
                    s,
                    field,
                    format!(
                        "has {} entries, t has {} (solution files written before the field existed lack it: solve again)",
                        v.len(),
                        s.t.len()
                    ),
                ));
            }
        }
    }
    let series = |f: &dyn Fn(&SolutionFile, usize) -> f64| -> Vec<(String, Vec<(f64, f64)>)> {
        solutions
            .iter()
            .map(|s| {
                let pts = (0..s.t.len()).map(|n| (s.t[n], f(s, n))).collect();
                (s.criterion.clone(), pts)
            })
            .collect()
    };
    let panels = vec![
        Panel::over_time(
            "kinetic energy".into(),
            "T [J]".into(),
            series(&|s, n| s.kinetic_energy[n]),
        ),
        Panel::over_time(
            "potential energy (gravity and springs)".into(),
            "V [J]".into(),
            series(&|s, n| s.potential_energy[n]),
        ),
        Panel::over_time(
            "total energy".into(),
            "E = T + V [J]".into(),
            series(&|s, n| s.kinetic_energy[n] + s.potential_energy[n]),
        ),
    ];
    stacked_panels(FIGURE, "Energies", &panels, 280, solutions)
}
