//! Muscle scenario files: the canonical muscle-driven finger is the page's problem, and
//! bad muscle input fails with the file, line, field and fix.
use dmocc::actuation::finger::index_finger_muscles;
use dmocc::scenario::{load, parse};
use std::path::Path;

fn canonical_text() -> String {
    std::fs::read_to_string("scenarios/index_finger_muscles.toml").unwrap()
}

#[test]
fn the_scenario_is_the_canonical_muscle_finger() {
    let s = load(Path::new("scenarios/index_finger_muscles.toml")).unwrap();
    let p = s.muscles.expect("a muscle-driven scenario");
    assert_eq!(p.muscles, index_finger_muscles());
    assert_eq!(p.criterion_name(), "min_excitation");
    assert_eq!(p.excitation_bounds, (0.01, 1.0));
    assert_eq!(p.activation_bounds, (0.01, 1.0));
    assert!(p.reserves.is_none());
    assert_eq!(p.base.intervals, 50);
}

fn error_of(from: &str, to: &str) -> String {
    let text = canonical_text();
    assert!(text.contains(from), "{from}");
    let bad = text.replacen(from, to, 1);
    match parse(&bad, "bad.toml") {
        Ok(_) => panic!("{to}: accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_muscle_input_names_file_line_field_and_fix() {
    let cases = [
        (
            "moment_arms = { mcp = 0.0121, pip = 0.0083 }",
            "moment_arms = { mcp = 0.0121, pip = 0.0083, dip = 0.001 }",
            "muscles[1].moment_arms.dip",
        ),
        (
            "max_isometric_force = 197.3",
            "max_isometric_force = -197.3",
            "muscles[0].max_isometric_force",
        ),
        (
            "max_isometric_force = 197.3",
            "max_isometric_force = 1e308",
            "muscles[0].max_isometric_force",
        ),
        (
            "optimal_fibre_length = 0.0749",
            "optimal_fibre_length = 0.0",
            "muscles[0].optimal_fibre_length",
        ),
        (
            "excitation_bounds = [0.01, 1.0]",
            "excitation_bounds = [0.01, 1.5]",
            "activation.excitation_bounds",
        ),
        (
            "moment_arms = { mcp = 0.0101,",
            "moment_arms = { wrist = 0.0101,",
            "muscles[0].moment_arms.wrist",
        ),
        (
            "activation_time = 0.015",
            "activation_time = -1.0",
            "activation.activation_time",
        ),
        (
            "\nname = \"min_excitation\"",
            "\nterms = [{ name = \"min_excitation\", exponent = 0.5 }]",
            "criterion.terms[0].exponent",
        ),
    ];
    for (from, to, field) in cases {
        let e = error_of(from, to);
        assert!(e.starts_with("bad.toml:"), "{e}");
        let line: usize = e.split(':').nth(1).unwrap().parse().unwrap_or(0);
        assert!(line > 0, "no line: {e}");
        assert!(e.contains(&format!("`{field}`")), "{field}: {e}");
        assert!(e.contains("fix:"), "{e}");
    }
}

#[test]
fn weighted_sums_with_torque_criteria_and_reserves_convert() {
    let text = canonical_text().replace(
        "name = \"min_excitation\"",
        "terms = [{ name = \"min_jerk\", weight = 1.0 }, { name = \"min_excitation\", weight = 10.0, exponent = 3.0, muscle_weights = [1, 1, 2, 2, 1, 1] }]",
    ) + "\n[reserves]\nbound = 1.0\nweight = 1e4\n";
    let s = parse(&text, "sum.toml").unwrap();
    let p = s.muscles.unwrap();
    assert_eq!(p.criterion_name(), "1*min_jerk+10*min_excitation^3");
    assert_eq!(
        p.muscle_terms[0].muscle_weights,
        vec![1.0, 1.0, 2.0, 2.0, 1.0, 1.0]
    );
    assert_eq!(p.reserves.unwrap().bound, 1.0);
}

#[test]
fn a_muscle_criterion_without_muscles_is_an_error() {
    let text = std::fs::read_to_string("scenarios/index_finger.toml")
        .unwrap()
        .replace("name = \"min_effort\"", "name = \"min_excitation\"");
    let e = parse(&text, "f.toml").unwrap_err().to_string();
    assert!(e.contains("needs muscles") && e.contains("fix:"), "{e}");
}
