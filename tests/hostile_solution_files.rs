//! Hostile input, solution files: crafted files are refused with the field named (no
//! panic in --warm-start, simulate or plot), a byte-order mark is accepted, and every
//! number dmocc writes reads back, NaN and infinities included, through every writer.
mod hostile_common;
use dmocc::report::SolutionFile;
use hostile_common::*;
use serde_json::{json, Value};

fn documented() -> (String, Value) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/index_finger/min_effort/solution.json"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    (text, v)
}

/// Crafted solution files and the field each must be refused for.
fn crafted() -> Vec<(&'static str, Value)> {
    let (_, v) = documented();
    let u0 = v["u"][0].clone();
    let mut cases = Vec::new();
    let mut n0 = v.clone();
    for (k, x) in [
        ("N", json!(0)),
        ("t", json!([0.0])),
        ("u", json!([u0])),
        ("tau", json!([])),
        ("tip", json!([])),
        ("momentum", json!([])),
        ("kinetic_energy", json!([])),
    ] {
        n0[k] = x;
    }
    cases.push(("N", n0));
    let n = v["N"].as_u64().unwrap() as usize;
    let mut zeros = v.clone();
    zeros["t"] = json!(vec![0.0; n + 1]);
    cases.push(("t", zeros));
    let mut reversed = v.clone();
    let mut t: Vec<Value> = v["t"].as_array().unwrap().clone();
    t.reverse();
    reversed["t"] = Value::Array(t);
    cases.push(("t", reversed));
    let mut dt0 = v.clone();
    dt0["dt"] = json!(0.0);
    cases.push(("dt", dt0));
    let mut short = v.clone();
    short["kinetic_energy"].as_array_mut().unwrap().pop();
    cases.push(("kinetic_energy", short));
    let mut momentum = v.clone();
    momentum["momentum"][3] = json!([1.0]);
    cases.push(("momentum", momentum));
    let mut joints = v.clone();
    joints["joints"] = json!([]);
    cases.push(("joints", joints));
    let mut jerk = v.clone();
    jerk["jerk"].as_array_mut().unwrap().pop();
    cases.push(("jerk", jerk));
    // Non-finite numbers (as the writer spells them) in each trajectory array.
    for (field, row) in [
        ("t", None),
        ("u", Some(0)),
        ("tau", Some(1)),
        ("tip", Some(2)),
    ] {
        let mut nan = v.clone();
        match row {
            None => nan[field][7] = json!("inf"),
            Some(c) => nan[field][7][c] = json!("nan"),
        }
        cases.push((field, nan));
    }
    cases
}

#[test]
fn a_non_finite_number_is_refused_with_its_row() {
    for (field, v) in crafted().into_iter().rev().take(4) {
        let e = SolutionFile::parse(&v.to_string(), "crafted.json").unwrap_err();
        assert!(e.to_string().contains("row 7"), "{field}: {e}");
    }
}

#[test]
fn a_missing_field_is_named_and_not_blamed_on_its_neighbour() {
    let (_, v) = documented();
    for field in ["status", "u", "dt"] {
        let mut w = v.clone();
        w.as_object_mut().unwrap().remove(field);
        let e = SolutionFile::parse(&w.to_string(), "crafted.json").unwrap_err();
        let e = e.to_string();
        assert!(e.contains(&format!("missing field `{field}`")), "{e}");
        assert!(!e.contains("field `report`"), "{e}");
    }
    // One missing inside a nested object is named with its parent.
    for (parent, field) in [("kkt", "stationarity"), ("starts", "tried")] {
        let mut w = v.clone();
        w[parent].as_object_mut().unwrap().remove(field);
        let e = SolutionFile::parse(&w.to_string(), "crafted.json").unwrap_err();
        let e = e.to_string();
        assert!(e.contains(&format!("field `{parent}`")), "{e}");
        assert!(e.contains(&format!("missing field `{field}`")), "{e}");
    }
}

#[test]
fn crafted_files_are_refused_with_the_field_named() {
    for (field, v) in crafted() {
        let e = SolutionFile::parse(&v.to_string(), "crafted.json").unwrap_err();
        assert!(
            e.to_string().contains(&format!("field `{field}`")),
            "{field}: {e}"
        );
    }
}

#[test]
fn crafted_files_never_panic_the_commands() {
    let dir = fresh("crafted");
    let scenario = finger_path();
    let s = scenario.to_str().unwrap();
    for (k, (field, v)) in crafted().into_iter().enumerate() {
        let file = dir.join(format!("c{k}.json"));
        std::fs::write(&file, v.to_string()).unwrap();
        let f = file.to_str().unwrap();
        for cmd in [
            vec![
                "solve",
                s,
                "--warm-start",
                f,
                "--quiet",
                "--starts",
                "1",
                "--out",
                "o",
            ],
            vec!["simulate", s, "--torques", f, "--out", "o"],
            vec!["plot", f, "--out", "o"],
        ] {
            let o = run_in(&dir, &cmd);
            assert_eq!(code(&o), Some(1), "{field} {cmd:?}: {}", err(&o));
            assert!(err(&o).contains(&format!("field `{field}`")), "{}", err(&o));
        }
    }
}

#[test]
fn a_byte_order_mark_is_accepted() {
    let (text, _) = documented();
    let with_bom = format!("\u{feff}{text}");
    let a = SolutionFile::parse(&with_bom, "bom.json").unwrap();
    let b = SolutionFile::parse(&text, "plain.json").unwrap();
    assert_eq!(a, b);
}

/// Bit-for-bit equal, NaN equal to NaN.
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

#[test]
fn non_finite_numbers_round_trip_through_solution_files() {
    let (text, _) = documented();
    let mut f = SolutionFile::parse(&text, "doc.json").unwrap();
    let specials = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        -0.0,
        1e300,
        5e-324,
    ];
    f.objective = f64::NAN;
    f.solve_seconds = f64::INFINITY;
    for (k, x) in specials.iter().enumerate() {
        f.kinetic_energy[k] = *x;
        f.jerk[k] = *x;
        f.momentum[k][0] = *x;
    }
    f.residuals.del_max = f64::NAN;
    f.residuals.target = f64::INFINITY;
    f.residuals.path = f64::NEG_INFINITY;
    f.criteria.insert("min_jerk".into(), f64::INFINITY);
    f.criteria.insert("min_effort".into(), f64::NAN);
    if let Some(h) = f.history.first_mut() {
        h.mu = f64::NEG_INFINITY;
        h.inf_du = f64::NAN;
    }
    let dir = fresh("nonfinite");
    let path = dir.join("solution.json");
    f.write(&path).unwrap();
    let written = std::fs::read_to_string(&path).unwrap();
    assert!(!written.contains("null"), "null written");
    assert!(written.contains("\"NaN\"") && written.contains("\"-inf\""));
    let g = SolutionFile::read(&path).unwrap();
    assert!(same(g.objective, f.objective) && same(g.solve_seconds, f.solve_seconds));
    for k in 0..f.kinetic_energy.len() {
        assert!(same(g.kinetic_energy[k], f.kinetic_energy[k]), "{k}");
        assert!(same(g.momentum[k][0], f.momentum[k][0]), "{k}");
    }
    for k in 0..f.jerk.len() {
        assert!(same(g.jerk[k], f.jerk[k]));
    }
    for (name, x) in &f.criteria {
        assert!(same(g.criteria[name], *x), "{name}");
    }
    assert!(same(g.residuals.del_max, f.residuals.del_max));
    assert!(same(g.residuals.target, f.residuals.target));
    assert!(same(g.residuals.path, f.residuals.path));
    if let (Some(a), Some(b)) = (g.history.first(), f.history.first()) {
        assert!(same(a.mu, b.mu) && same(a.inf_du, b.inf_du));
    }
    // Files of older versions, with null for NaN, still read.
    let old = written.replacen("\"NaN\"", "null", 1);
    SolutionFile::parse(&old, "old.json").unwrap();
}

/// The torques of a solution file replaced by 1e200 N m (finite, inside the file's bounds
/// of +-1e250 N m): a warm start from it overflows min_effort's dt sum tau^2 to inf at the
/// first evaluation.
fn with_huge_torques(path: &std::path::Path) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut v: Value = serde_json::from_str(&text).unwrap();
    for row in v["tau"].as_array_mut().unwrap() {
        for t in row.as_array_mut().unwrap() {
            *t = json!(1e200);
        }
    }
    std::fs::write(path, v.to_string()).unwrap();
}

/// Every file of `dir` (a solve's output folder) that dmocc wrote reads back: the JSON
/// files (null only where documented: the objective of a failed start, and the report
/// options a model does not set) and trajectory.csv
/// (rows of numbers of the header's width). Returns the non-finite numbers the JSON holds.
fn every_file_reads_back(dir: &std::path::Path) -> usize {
    let mut non_finite = 0;
    for name in ["solution.json", "guess.json"] {
        let path = dir.join(name);
        let text = std::fs::read_to_string(&path).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let mut rest = v.clone();
        rest["starts"]["objectives"] = json!([]);
        rest["report"] = json!({});
        assert!(!rest.to_string().contains("null"), "{name} holds null");
        non_finite += text.matches("\"inf\"").count() + text.matches("\"NaN\"").count();
        SolutionFile::read(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let width = lines.next().unwrap().split(',').count();
    for line in lines {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields.len(), width, "{line}");
        for v in fields.iter().filter(|v| !v.is_empty()) {
            v.parse::<f64>()
                .unwrap_or_else(|_| panic!("`{v}` in {line}"));
        }
    }
    non_finite
}

/// An evaluation error (Invalid_Number_Detected, exit 8) writes non-finite numbers, and
/// every writer's file reads back: solve's solution.json, guess.json and trajectory.csv,
/// a warm start from the failed solution, and a sweep's summary.csv and point folders.
#[test]
fn every_writer_reads_back_after_an_evaluation_error() {
    let dir = fresh("writers");
    let text = finger(&[(
        "torque_bounds = [-1.0, 1.0]",
        "torque_bounds = [-1e250, 1e250]",
    )]);
    std::fs::write(dir.join("s.toml"), &text).unwrap();
    let solve = |out: &str, warm: &str| {
        let mut args = vec![
            "solve",
            "s.toml",
            "--intervals",
            "10",
            "--starts",
            "1",
            "--quiet",
            "--criterion",
            "min_effort",
            "--out",
            out,
            "--write-guess",
        ];
        if !warm.is_empty() {
            args.extend(["--warm-start", warm]);
        }
        run_in(&dir, &args)
    };
    let o = solve("o0", "");
    assert_eq!(code(&o), Some(0), "{}", err(&o));
    with_huge_torques(&dir.join("o0/solution.json"));
    let o = solve("o", "o0/solution.json");
    assert_eq!(code(&o), Some(8), "{}", err(&o));
    assert!(err(&o).contains("non-finite"), "{}", err(&o));
    let solution = SolutionFile::read(&dir.join("o/solution.json")).unwrap();
    assert_eq!(solution.status, "Invalid_Number_Detected");
    assert!(
        every_file_reads_back(&dir.join("o")) > 0,
        "the test needs non-finite numbers"
    );
    // The failed solution warm-starts a new solve: refused as non-finite or used; never a
    // read error about the file's format.
    let o = solve("o2", "o/solution.json");
    assert!(!err(&o).contains("invalid type"), "{}", err(&o));
    assert!(code(&o).is_some(), "{}", err(&o));
    // A sweep (one start per point) whose new point warm-starts from the nearest solved
    // point, whose torques overflow: its row and folder are written with the evaluation error and read back.
    let sweep = |values: &str| {
        run_in(
            &dir,
            &[
                "sweep",
                "s.toml",
                "--vary",
                values,
                "--vary",
                "N=10",
                "--vary",
                "solver.starts=1",
                "--criterion",
                "min_effort",
                "--quiet",
                "--out",
                "sw",
            ],
        )
    };
    let o = sweep("T=1.0,1.2");
    assert_eq!(code(&o), Some(0), "{}", err(&o));
    for entry in std::fs::read_dir(dir.join("sw/points")).unwrap() {
        with_huge_torques(&entry.unwrap().path().join("solution.json"));
    }
    let o = sweep("T=1.0,1.1,1.2");
    assert!(code(&o).is_some(), "{}", err(&o));
    let summary = std::fs::read_to_string(dir.join("sw/summary.csv")).unwrap();
    let rows: Vec<&str> = summary.lines().skip(1).collect();
    assert_eq!(rows.len(), 3, "{summary}");
    assert!(
        rows.iter().any(|r| r.contains("Invalid_Number_Detected")),
        "{summary}"
    );
    for entry in std::fs::read_dir(dir.join("sw/points")).unwrap() {
        let p = entry.unwrap().path();
        dmocc::scenario::load(&p.join("scenario.toml")).unwrap();
        SolutionFile::read(&p.join("solution.json")).unwrap();
    }
}

/// `plot` of a solution whose criterion name is 10,000 characters long writes files with
/// short names (the name shortened with a hash), and `plot` of a CSV table says that it
/// draws solution files.
#[test]
fn plot_shortens_long_names_and_names_what_it_reads() {
    let dir = fresh("plot_names");
    let (_, mut v) = documented();
    v["criterion"] = json!("c".repeat(10_000));
    std::fs::write(dir.join("long.json"), v.to_string()).unwrap();
    let o = run_in(&dir, &["plot", "long.json", "--out", "pl"]);
    assert!(matches!(code(&o), Some(0) | Some(10)), "{}", err(&o));
    for f in files_below(&dir.join("pl")) {
        let name = f.file_name().unwrap().to_string_lossy().len();
        assert!(name <= 100, "{} characters: {}", name, f.display());
    }
    std::fs::write(dir.join("trajectory.csv"), "t,u0\n0,0\n").unwrap();
    let o = run_in(&dir, &["plot", "trajectory.csv", "--out", "pl2"]);
    assert_eq!(code(&o), Some(1), "{}", err(&o));
    assert!(err(&o).contains("plot draws solution files"), "{}", err(&o));
}
