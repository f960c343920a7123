//! The discretisation-quality figures, drawn from a solution file whose `quality` field is
//! filled in (built here, as the solver will write it): series per criterion and panel,
//! the warning thresholds, the round trip through JSON, and a report that leaves the
//! figures out (with the reason) when a file has no quality section.
mod report_common;
use dmocc::report::model_data::Quality;
use dmocc::report::{all_figures, figures, SolutionFile};
use report_common::{check_coordinates, check_well_formed, count_tags_with, four, PAPER};

fn with_quality(mut s: SolutionFile) -> SolutionFile {
    let n = s.n;
    let energy: Vec<f64> = (0..=n).map(|k| 1e-3 * (k as f64 / n as f64)).collect();
    let work: Vec<f64> = (0..=n).map(|k| 0.99e-3 * (k as f64 / n as f64)).collect();
    let joint_step: Vec<Vec<f64>> = (0..n)
        .map(|k| {
            s.u[k + 1]
                .iter()
                .zip(&s.u[k])
                .map(|(a, b)| (a - b).abs())
                .collect()
        })
        .collect();
    let body_rotation_deg: Vec<Vec<f64>> = joint_step
        .iter()
        .map(|r| {
            let mut acc = 0.0;
            r.iter()
                .map(|v| {
                    acc += v.to_degrees();
                    acc
                })
                .collect()
        })
        .collect();
    s.quality = Some(Quality {
        energy_change: energy[n] - energy[0],
        work_total: work[n],
        balance_abs: (energy[n] - energy[0] - work[n]).abs(),
        balance_rel: 0.01,
        balance_max_abs: (energy[n] - energy[0] - work[n]).abs(),
        balance_max_rel: 0.01,
        balance_max_node: n,
        max_joint_step: vec![0.1; 3],
        max_body_rotation_deg: vec![5.0; 3],
        energy,
        work,
        joint_step,
        body_rotation_deg,
        replay_deviation: 1e-9,
        replay_failures: 0,
        replay_windows: n,
        rotational: vec![true; 3],
        step_bound_deg: Some(20.0),
        step_bound_active: 0,
        resolved: true,
        warnings: Vec::new(),
    });
    s
}

fn check(svg: &str) {
    let names = check_well_formed(svg).unwrap();
    assert_eq!(names[0], "svg");
    assert!(check_coordinates(svg).unwrap() > 50);
}

#[test]
fn the_balance_figure_has_three_panels_per_criterion() {
    let sols: Vec<SolutionFile> = four().into_iter().map(with_quality).collect();
    let svg = figures::quality_balance(&sols).unwrap();
    check(&svg);
    for c in PAPER {
        let n = count_tags_with(&svg, "polyline", &format!("class=\"series {c}\""));
        assert_eq!(n, 3, "{c}");
    }
    for label in ["E_n - E_0 [J]", "W_n [J]", "E_n - E_0 - W_n [J]"] {
        assert!(svg.contains(label), "{label}");
    }
}

#[test]
fn the_step_figure_shows_both_thresholds() {
    let sols: Vec<SolutionFile> = four().into_iter().map(with_quality).collect();
    let svg = figures::quality_steps(&sols).unwrap();
    check(&svg);
    for c in PAPER {
        // Angles and body rotations (the synthetic finger has no lengths).
        let n = count_tags_with(&svg, "polyline", &format!("class=\"series {c}\""));
        assert_eq!(n, 2, "{c}");
    }
    assert!(svg.contains("per-step bound 20 deg"));
    assert!(svg.contains("warning: 30 deg per step"));
    // The largest per-step change of an angle is drawn in degrees: the largest y value of
    // the first panel's series lies below the 20 deg bound line for the smooth synthetic
    // motion, whose largest step is under 4 deg.
    let largest = sols
        .iter()
        .flat_map(|s| s.quality.as_ref().unwrap().joint_step.iter().flatten())
        .fold(0.0f64, |m, v| m.max(v.to_degrees()));
    assert!(largest > 0.5 && largest < 20.0, "{largest}");
}

#[test]
fn the_quality_section_round_trips_and_is_optional() {
    let s = with_quality(report_common::synthetic("min_jerk", 3, 10));
    let text = serde_json::to_string_pretty(&s).unwrap();
    let back = SolutionFile::parse(&text, "q.json").unwrap();
    assert_eq!(back.quality, s.quality);
    // A file without the field reads as None; a figure then names the field.
    let mut v = serde_json::to_value(&s).unwrap();
    v.as_object_mut().unwrap().remove("quality");
    let back = SolutionFile::parse(&v.to_string(), "q.json").unwrap();
    assert!(back.quality.is_none());
    let msg = figures::quality_steps(&[back]).unwrap_err().to_string();
    assert!(msg.contains("field `quality`"), "{msg}");
}

#[test]
fn a_report_leaves_the_quality_figures_out_and_says_why() {
    let mut sols: Vec<SolutionFile> = four().into_iter().map(with_quality).collect();
    let f = all_figures(&sols);
    assert!(f.omitted.is_empty(), "{:?}", f.omitted);
    assert!(f.drawn.iter().any(|d| d.0 == "quality_balance"));
    assert!(f.drawn.iter().any(|d| d.0 == "quality_steps"));
    sols[2].quality = None;
    sols[1].history.clear();
    let f = all_figures(&sols);
    assert!(!f.drawn.iter().any(|d| d.0.starts_with("quality")));
    // The other figures are still drawn, convergence without the solution lacking history.
    assert!(f.drawn.iter().any(|d| d.0 == "convergence"));
    assert!(f.drawn.iter().any(|d| d.0 == "joint_torques"));
    let conv = &f.drawn.iter().find(|d| d.0 == "convergence").unwrap().2;
    assert_eq!(
        count_tags_with(conv, "polyline", "class=\"series min_torque_change\""),
        0
    );
    let why: Vec<String> = f.omitted.iter().map(|o| o.1.clone()).collect();
    assert!(
        why.iter()
            .any(|w| w.contains("min_torque_change") && w.contains("history")),
        "{why:?}"
    );
}
