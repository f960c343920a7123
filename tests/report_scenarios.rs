//! `dmocc compare` on every shipped scenario (coarse grid, one start): the report and
//! every figure are written for any model, each figure is well-formed SVG with finite
//! coordinates and the right number of series and panels, the spiral comparison and the
//! paper's column appear only where the scenario asks for them, and whatever is left out
//! is listed in the report and reflected in the exit status.
mod report_common;
use dmocc::report::SolutionFile;
use report_common::{check_coordinates, check_well_formed, count_tags_with};
use std::path::{Path, PathBuf};
use std::process::Command;

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn series(svg: &str, class: &str, criterion: &str) -> usize {
    count_tags_with(svg, "polyline", &format!("class=\"{class} {criterion}\""))
}

/// Number of text lines (plotters writes each label on its own line) ending with `end`.
fn text_lines(svg: &str, end: &str) -> usize {
    svg.lines().filter(|l| l.trim_end().ends_with(end)).count()
}

fn compare(scenario: &str) {
    let out: PathBuf = std::env::temp_dir().join(format!(
        "dmocc-report-scenarios-{scenario}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&out);
    let file = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(format!("{scenario}.toml"));
    let run = Command::new(env!("CARGO_BIN_EXE_dmocc"))
        .args(["compare", file.to_str().unwrap(), "--out"])
        .arg(&out)
        .args(["--intervals", "12", "--starts", "1", "--quiet"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr).to_string();
    let code = run.status.code().unwrap();
    let html = read(&out.join("report.html"));
    // Which criteria were solved: the sub-folders with a solution file.
    let mut solutions: Vec<SolutionFile> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| {
            let folder = e.unwrap().path();
            let p = folder.join("solution.json");
            p.exists().then(|| {
                // Each file names its criterion as its folder and the report do (a
                // muscle-driven sum too: `min_jerk+10min_excitation`).
                let f = SolutionFile::read(&p).unwrap();
                assert_eq!(f.criterion, folder.file_name().unwrap().to_string_lossy());
                f
            })
        })
        .collect();
    solutions.sort_by(|a, b| a.criterion.cmp(&b.criterion));
    assert!(solutions.len() >= 2, "{scenario}: {stderr}");
    let first = &solutions[0];
    let (d, bodies) = (first.joints.len(), first.bodies.len());
    assert!(d >= 1 && bodies >= 1, "{scenario}");
    for s in &solutions {
        assert_eq!(s.coordinate_kinds.len(), d, "{scenario}: kinds");
        for b in &s.bodies {
            assert_eq!(b.points.len(), s.n + 1, "{scenario}: {} nodes", b.name);
        }
    }
    // Every figure file is well-formed, with finite coordinates.
    let svgs: Vec<PathBuf> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "svg"))
        .collect();
    for p in &svgs {
        let svg = read(p);
        let names = check_well_formed(&svg).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert_eq!(names[0], "svg");
        check_coordinates(&svg).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    }
    let figure = |name: &str| read(&out.join(format!("{name}.svg")));
    let coords = figure("joint_coordinates");
    let torques = figure("joint_torques");
    let energies = figure("energies");
    let snapshots = figure("snapshots");
    for s in &solutions {
        let c = s.criterion.as_str();
        assert_eq!(
            series(&coords, "series", c),
            d,
            "{scenario} {c}: coordinate panels"
        );
        assert_eq!(
            series(&torques, "series", c),
            d,
            "{scenario} {c}: torque panels"
        );
        assert_eq!(
            series(&energies, "series", c),
            3,
            "{scenario} {c}: energy panels"
        );
        assert_eq!(
            series(&snapshots, "body", c),
            4 * bodies,
            "{scenario} {c}: snapshot bodies"
        );
        let anim = figure(&format!(
            "animation_{}",
            c.replace(
                |ch: char| !(ch.is_ascii_alphanumeric() || "_-".contains(ch)),
                "_"
            )
        ));
        assert_eq!(
            series(&anim, "body", c),
            bodies,
            "{scenario} {c}: animated bodies"
        );
        assert_eq!(
            anim.matches("<animate ").count(),
            bodies,
            "{scenario} {c}: one animation per body"
        );
    }
    // The muscle figures: one series per muscle for every muscle-driven solution.
    for name in [
        "muscle_excitations",
        "muscle_activations",
        "muscle_forces",
        "muscle_fibre_lengths",
        "muscle_fibre_velocities",
    ] {
        let driven: Vec<&SolutionFile> = solutions.iter().filter(|s| s.muscles.is_some()).collect();
        assert_eq!(
            out.join(format!("{name}.svg")).exists(),
            !driven.is_empty(),
            "{scenario}: {name}"
        );
        for s in driven {
            let m = s.muscles.as_ref().unwrap().len();
            assert_eq!(
                series(&figure(name), "series", &s.criterion),
                m,
                "{scenario} {}: {name}",
                s.criterion
            );
        }
    }
    // Panel titles: one per coordinate.
    for name in &first.joints {
        assert!(
            coords.contains(&format!("({name})")),
            "{scenario}: panel of {name}"
        );
    }
    // Units by kind: lengths in m and forces in N exactly when the model has a free joint.
    let lengths = first
        .coordinate_kinds
        .iter()
        .filter(|k| **k == dmocc::report::model_data::CoordinateKind::Length)
        .count();
    assert_eq!(
        text_lines(&coords, " [m]"),
        lengths,
        "{scenario}: length panels"
    );
    assert_eq!(
        text_lines(&torques, " [N]"),
        lengths,
        "{scenario}: force panels"
    );
    assert_eq!(
        text_lines(&coords, " [rad]"),
        d - lengths,
        "{scenario}: angle panels"
    );
    assert_eq!(
        text_lines(&torques, " [N m]"),
        d - lengths,
        "{scenario}: torque panels"
    );
    // Point paths: one series per point and projection.
    let points = first.points.len();
    if points > 0 {
        let paths = figure("point_paths");
        let projections = text_lines(&paths, " projection");
        assert!(
            (1..=3).contains(&projections),
            "{scenario}: {projections} projections"
        );
        for s in &solutions {
            assert_eq!(
                series(&paths, "series", &s.criterion),
                points * projections,
                "{scenario} {}: point paths",
                s.criterion
            );
        }
    }
    // The spiral comparison and the paper's column only where the scenario asks.
    let spiral = first.report.spiral.is_some();
    assert_eq!(
        out.join("tip_paths.svg").exists(),
        spiral,
        "{scenario}: tip_paths"
    );
    assert_eq!(html.contains("id=\"table2\""), spiral, "{scenario}: table2");
    assert_eq!(
        html.contains("paper Table 2"),
        first.report.paper_table2,
        "{scenario}: paper column"
    );
    if spiral {
        let tips = figure("tip_paths");
        for s in &solutions {
            assert_eq!(
                series(&tips, "spiral", &s.criterion),
                1,
                "{scenario}: spiral"
            );
        }
    } else {
        assert!(
            !html.contains("pole at the MCP") && !html.contains("Fingertip"),
            "{scenario}: finger labels in a report without a spiral"
        );
    }
    // Left out: every note of the output is in the report, and the exit status says so.
    let notes: Vec<&str> = stderr.lines().filter(|l| l.starts_with("note: ")).collect();
    let ok_status = solutions.iter().all(|s| s.status == "Solve_Succeeded");
    if ok_status {
        assert_eq!(
            code,
            if notes.is_empty() { 0 } else { 10 },
            "{scenario}: {stderr}"
        );
    }
    let figures_left_out = html.matches("class=\"omitted\"").count();
    let criteria_left_out = html.matches(" left out</td>").count();
    assert_eq!(
        figures_left_out + criteria_left_out,
        notes.len(),
        "{scenario}: {stderr}"
    );
    assert_eq!(
        html.matches("<figure>").count(),
        svgs.len(),
        "{scenario}: every figure inlined"
    );
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn index_finger() {
    compare("index_finger");
}

#[test]
fn index_finger_universal() {
    compare("index_finger_universal");
}

#[test]
fn two_link_arm() {
    compare("two_link_arm");
}

#[test]
fn double_pendulum() {
    compare("double_pendulum");
}

#[test]
fn double_pendulum_reach_up() {
    compare("double_pendulum_reach_up");
}

#[test]
fn free_body_reorientation() {
    compare("free_body_reorientation");
}

#[test]
fn five_finger_hand() {
    compare("five_finger_hand");
}

#[test]
fn index_finger_muscles() {
    compare("index_finger_muscles");
}

#[test]
fn every_shipped_scenario_is_tested_here() {
    let source = include_str!("report_scenarios.rs");
    for e in std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios")).unwrap() {
        let p = e.unwrap().path();
        let stem = p.file_stem().unwrap().to_string_lossy().to_string();
        assert!(
            source.contains(&format!("compare(\"{stem}\")")),
            "scenarios/{stem}.toml has no report test"
        );
    }
}

#[test]
fn a_model_without_report_options_or_point_targets_is_drawn_as_itself() {
    // A double pendulum swung to a final configuration, built in code (no `[report]`, no
    // point target): the general figures draw it (its two bodies, one panel per joint),
    // not the finger-only ones of solution files without body skeletons.
    use dmocc::mechanics::builder::{SystemBuilder, BASE};
    use dmocc::mechanics::{Matter, Shape};
    use dmocc::ocp::builder::ProblemBuilder;
    let rod = Shape::Cylinder {
        length: 0.5,
        radius: 0.02,
    };
    let mut b = SystemBuilder::new([0.0, 0.0, -9.81]);
    let upper = b.body("upper", rod.clone(), Matter::Mass(1.0)).unwrap();
    let lower = b.body("lower", rod, Matter::Mass(1.0)).unwrap();
    b.revolute("shoulder", BASE, upper, [1.0, 0.0, 0.0]);
    b.revolute("elbow", upper, lower, [1.0, 0.0, 0.0]);
    let problem = ProblemBuilder::new(b.build().unwrap(), 1.0, 10)
        .initial_deg(&[-90.0, 0.0])
        .final_configuration_deg(&[-45.0, 10.0])
        .criterion("min_torque_change")
        .build()
        .unwrap();
    let solution = problem
        .solve(&dmocc::ocp::solve::SolveOptions::default())
        .unwrap();
    let residuals =
        dmocc::ocp::checks::residuals_in(&problem, solution.transcription, &solution.trajectory)
            .unwrap();
    let names = ["shoulder".to_string(), "elbow".to_string()];
    let file = SolutionFile::new("pendulum", &problem, &solution, &names, residuals);
    let f = dmocc::report::all_figures(std::slice::from_ref(&file));
    let drawn = |name: &str| {
        f.drawn
            .iter()
            .find(|(n, ..)| n == name)
            .map(|d| d.2.clone())
    };
    let coords = drawn("joint_coordinates").expect("joint coordinates drawn");
    assert_eq!(series(&coords, "series", &file.criterion), 2);
    assert!(drawn("energies").is_some());
    let snapshots = drawn("snapshots").expect("snapshots drawn");
    assert_eq!(series(&snapshots, "body", &file.criterion), 4 * 2);
    assert!(!snapshots.contains("Finger"), "drawn as a finger");
}
