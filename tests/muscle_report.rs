//! Muscle fields of solution files and the muscle figures: well-formed SVG with one panel
//! per muscle and one line per muscle-driven solution; torque-driven solutions are left out.
mod report_common;
use dmocc::report::figures::muscles::{muscle_figures, MuscleSeries};
use dmocc::report::SolutionFile;
use report_common::{check_coordinates, check_well_formed, count_tags_with, synthetic};

fn with_muscles(mut s: SolutionFile, k: usize) -> SolutionFile {
    let n = s.tau.len();
    let m = 6;
    let grid = |rows: usize, f: &dyn Fn(usize, usize) -> f64| -> Vec<Vec<f64>> {
        (0..rows)
            .map(|r| (0..m).map(|j| f(r, j)).collect())
            .collect()
    };
    s.muscles = Some(
        ["FDP", "FDS", "EDC", "EIP", "LUM", "UI"]
            .map(String::from)
            .to_vec(),
    );
    s.a = Some(grid(n + 1, &|r, j| 0.01 + 0.01 * ((r + j + k) % 7) as f64));
    s.e = Some(grid(n, &|r, j| 0.01 + 0.02 * ((r * j + k) % 5) as f64));
    s.muscle_force = Some(grid(n, &|r, j| 1.0 + (r + j) as f64 * 0.1));
    s.norm_fibre_length = Some(grid(n, &|r, j| 0.8 + 0.01 * ((r + j) % 30) as f64));
    s.norm_fibre_velocity = Some(grid(n, &|r, j| -0.3 + 0.02 * ((r + 2 * j) % 30) as f64));
    s
}

#[test]
fn muscle_fields_read_back_and_figures_have_a_panel_per_muscle() {
    let torque = synthetic("min_effort", 0, 20);
    let a = with_muscles(synthetic("min_excitation", 1, 20), 1);
    let b = with_muscles(synthetic("min_activation", 2, 20), 2);
    let text = serde_json::to_string(&a).unwrap();
    let back: SolutionFile = serde_json::from_str(&text).unwrap();
    assert_eq!(back, a);
    let plain = serde_json::to_string(&torque).unwrap();
    assert!(
        !plain.contains("norm_fibre_length"),
        "no muscle fields on torque solutions"
    );
    let figures = muscle_figures(&[torque.clone(), a, b]).unwrap();
    assert_eq!(figures.len(), MuscleSeries::ALL.len());
    for (stem, svg) in &figures {
        check_well_formed(svg).unwrap_or_else(|e| panic!("{stem}: {e}"));
        check_coordinates(svg).unwrap_or_else(|e| panic!("{stem}: {e}"));
        for c in ["min_excitation", "min_activation"] {
            let lines = count_tags_with(svg, "polyline", &format!("class=\"series {c}\""));
            assert_eq!(lines, 6, "{stem}/{c}: one line per muscle panel");
        }
        assert_eq!(
            count_tags_with(svg, "polyline", "class=\"series min_effort\""),
            0
        );
    }
    assert!(muscle_figures(&[torque]).unwrap().is_empty());
}
