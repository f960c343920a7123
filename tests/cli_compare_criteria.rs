//! `dmocc compare --criteria` on both kinds of scenario: a muscle-driven scenario solves
//! exactly the criteria named (torque-driven and muscle ones; each solution.json names its
//! criterion as its folder does), a torque-driven scenario
//! refuses a muscle criterion with exit 2, and an unknown name is a usage error.
use std::path::Path;
use std::process::Command;

const EXE: &str = env!("CARGO_BIN_EXE_dmocc");

fn scenario(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name)
        .display()
        .to_string()
}

fn folders(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.path().join("solution.json").is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_muscle_compare_solves_the_criteria_it_is_given() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("compare_criteria_muscles");
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(EXE)
        .args(["compare", &scenario("index_finger_muscles.toml")])
        .args(["--intervals", "12", "--starts", "1", "--quiet"])
        .args([
            "--criteria",
            "min_excitation,min_effort,min_jerk+10min_excitation",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    let names = ["min_effort", "min_excitation", "min_jerk+10min_excitation"];
    assert_eq!(folders(&out), names, "{stderr}");
    for name in names {
        let f = dmocc::report::SolutionFile::read(&out.join(name).join("solution.json")).unwrap();
        assert_eq!(f.status, "Solve_Succeeded", "{name}");
        // The file names its criterion as the folder and the report do.
        assert_eq!(f.criterion, name);
    }
}

#[test]
fn muscle_criteria_on_a_torque_driven_scenario_and_unknown_names_are_usage_errors() {
    for (file, criteria, says) in [
        (
            "two_link_arm.toml",
            "min_effort,min_activation",
            "no [muscles] table",
        ),
        ("two_link_arm.toml", "min_nothing", "not a criterion"),
        (
            "two_link_arm.toml",
            "min_effort,min_jerk,min_effort",
            "twice",
        ),
    ] {
        let o = Command::new(EXE)
            .args([
                "compare",
                &scenario(file),
                "--criteria",
                criteria,
                "--quiet",
            ])
            .args(["--out", "/nonexistent/never-written"])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{criteria}: {stderr}");
        assert!(stderr.contains(says), "{criteria}: {stderr}");
    }
}

/// `dmocc solve --criterion` on a muscle-driven scenario: a muscle criterion is solved
/// (the file names it), a torque criterion solves the torque-driven skeleton, and options
/// the muscle-driven solve does not honour are refused (exit 2) instead of being ignored.
#[test]
fn a_muscle_solve_takes_its_criteria_and_refuses_what_it_cannot_honour() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("solve_criteria_muscles");
    let _ = std::fs::remove_dir_all(&out);
    let solve = |extra: &[&str], folder: &str| {
        Command::new(EXE)
            .args(["solve", &scenario("index_finger_muscles.toml")])
            .args(["--intervals", "12", "--quiet", "--out"])
            .arg(out.join(folder))
            .args(extra)
            .output()
            .unwrap()
    };
    for (criterion, muscles) in [("min_activation", true), ("min_effort", false)] {
        let o = solve(&["--criterion", criterion], criterion);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let f =
            dmocc::report::SolutionFile::read(&out.join(criterion).join("solution.json")).unwrap();
        assert_eq!(f.criterion, criterion);
        assert_eq!(f.status, "Solve_Succeeded");
        assert_eq!(f.muscles.is_some(), muscles, "{criterion}");
        // Both print the quality verdict that solution.json holds.
        let stdout = String::from_utf8_lossy(&o.stdout);
        let resolved = f.quality.as_ref().expect("a quality section").resolved;
        let verdict = if resolved {
            ": resolved"
        } else {
            "UNDER-RESOLVED"
        };
        assert!(
            stdout.contains("quality: balance") && stdout.contains(verdict),
            "{criterion}: {stdout}"
        );
    }
    for flag in [
        &["--warm-start", "x.json"][..],
        &["--refine"],
        &["--starts", "3"],
    ] {
        let o = solve(flag, "refused");
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flag:?}: {stderr}");
        assert!(
            stderr.contains("not supported on a muscle-driven scenario"),
            "{stderr}"
        );
        assert!(!out.join("refused").exists(), "{flag:?} wrote files");
    }
}
