//! Missing or malformed fields fail with an error naming the field: in the solution file
//! (through SolutionFile::parse) and in the figures that need a field.
mod report_common;
use dmocc::report::figures::{self, FINGER_SEGMENT_LENGTHS};
use dmocc::report::{write_figures, ReportError, SolutionFile};
use report_common::{four, synthetic};

fn json_without(field: &str) -> String {
    let mut v = serde_json::to_value(synthetic("min_jerk", 3, 10)).unwrap();
    v.as_object_mut().unwrap().remove(field).unwrap();
    serde_json::to_string_pretty(&v).unwrap()
}

#[test]
fn a_complete_file_round_trips() {
    let s = synthetic("min_jerk", 3, 10);
    let text = serde_json::to_string_pretty(&s).unwrap();
    let back = SolutionFile::parse(&text, "ok.json").unwrap();
    assert_eq!(back, s);
    figures::tip_paths(&[back]).unwrap();
}

#[test]
fn a_missing_field_is_named() {
    for field in ["tip", "tau", "history", "kinetic_energy", "criteria"] {
        let err = SolutionFile::parse(&json_without(field), "sol.json").unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("sol.json"), "{msg}");
        assert!(msg.contains(&format!("`{field}`")), "{field}: {msg}");
    }
}

#[test]
fn inconsistent_arrays_are_named() {
    let mut s = synthetic("min_jerk", 3, 10);
    s.u[4].pop();
    let text = serde_json::to_string(&s).unwrap();
    let msg = SolutionFile::parse(&text, "sol.json")
        .unwrap_err()
        .to_string();
    assert!(msg.contains("field `u`"), "{msg}");
    let mut s = synthetic("min_jerk", 3, 10);
    s.tip[2] = vec![0.0, 1.0];
    let text = serde_json::to_string(&s).unwrap();
    let msg = SolutionFile::parse(&text, "sol.json")
        .unwrap_err()
        .to_string();
    assert!(msg.contains("field `tip`"), "{msg}");
}

#[test]
fn a_malformed_value_is_located() {
    // A value of the wrong type: the message names the field, the line and the column.
    let text = json_without("tau").replacen('{', "{\n  \"tau\": \"oops\",", 1);
    let msg = SolutionFile::parse(&text, "sol.json")
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("line 2") && msg.contains("field `tau`"),
        "{msg}"
    );
    // Deep inside an array too.
    let mut s = synthetic("min_jerk", 3, 10);
    s.u[4][1] = 0.123456789;
    let text = serde_json::to_string_pretty(&s)
        .unwrap()
        .replacen("0.123456789", "\"x\"", 1);
    let msg = SolutionFile::parse(&text, "sol.json")
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("field `u`") && msg.contains("sol.json"),
        "{msg}"
    );
}

#[test]
fn figures_name_the_field_they_miss() {
    let mut sols = four();
    sols[2].history.clear();
    let msg = figures::convergence(&sols).unwrap_err().to_string();
    assert!(
        msg.contains("min_kinetic_energy") && msg.contains("field `history`"),
        "{msg}"
    );

    let mut sols = four();
    sols[1].tip.clear();
    let msg = figures::tip_paths(&sols).unwrap_err().to_string();
    assert!(
        msg.contains("min_torque_change") && msg.contains("field `tip`"),
        "{msg}"
    );
    let msg = figures::spiral_differences(&sols).unwrap_err().to_string();
    assert!(msg.contains("field `tip`"), "{msg}");

    let mut sols = four();
    sols[0].jerk.pop();
    let msg = figures::energy_and_jerk(&sols).unwrap_err().to_string();
    assert!(msg.contains("field `jerk`"), "{msg}");

    let mut sols = four();
    sols[3].kinetic_energy.clear();
    let msg = figures::energy_and_jerk(&sols).unwrap_err().to_string();
    assert!(msg.contains("field `kinetic_energy`"), "{msg}");

    let sols = four();
    let msg = figures::snapshots(&sols, &FINGER_SEGMENT_LENGTHS[..2])
        .unwrap_err()
        .to_string();
    assert!(msg.contains("field `u`"), "{msg}");

    // A path whose start and end have the same polar angle: the spiral is undefined.
    let mut sols = four();
    let first = sols[0].tip[0].clone();
    let last = sols[0].tip.last_mut().unwrap();
    *last = first.iter().map(|v| v * 0.5).collect();
    let msg = figures::tip_paths(&sols).unwrap_err().to_string();
    assert!(
        msg.contains("field `tip`") && msg.contains("theta_N = theta_0"),
        "{msg}"
    );

    assert!(figures::joint_torques(&[])
        .unwrap_err()
        .to_string()
        .contains("no solutions"));

    // Through write_figures: the error names the figure and the field.
    let mut sols = four();
    sols[0].history.clear();
    let dir = std::env::temp_dir().join(format!("dmocc-report-errors-{}", std::process::id()));
    match write_figures(&dir, &sols) {
        Err(ReportError::Figure(e)) => assert!(e.to_string().contains("`history`"), "{e}"),
        other => panic!("expected a figure error, got {other:?}"),
    }
    let _ = std::fs::remove_dir_all(&dir);
}
