//! `dmocc compare --refine`: every criterion's solution is refined on 2N, 4N, ... and each
//! folder holds the finest solution with its sequence of grids, which the tool reads back.
use dmocc::report::SolutionFile;
use std::path::Path;
use std::process::Command;

#[test]
fn compare_refines_every_criterion_and_records_the_grids() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_refine");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/two_link_arm.toml");
    let o = Command::new(env!("CARGO_BIN_EXE_dmocc"))
        .current_dir(&dir)
        .args(["compare", scenario.to_str().unwrap()])
        .args(["--criteria", "min_effort,min_torque_change"])
        .args(["--intervals", "15", "--starts", "1", "--refine", "1e-2"])
        .args(["--quiet", "--out", "o"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    println!("{}\n{stderr}", String::from_utf8_lossy(&o.stdout));
    // 0, or 10 when a figure is left out; never a solve failure.
    assert!(matches!(o.status.code(), Some(0) | Some(10)), "{stderr}");
    for criterion in ["min_effort", "min_torque_change"] {
        let f = SolutionFile::read(&dir.join("o").join(criterion).join("solution.json")).unwrap();
        let levels = f.refinement.as_ref().expect("the grids are recorded");
        assert!(levels.len() >= 2, "{criterion}: {} grids", levels.len());
        for (k, l) in levels.iter().enumerate() {
            assert_eq!(l.intervals, 15 << k, "{criterion}: grid {k}");
            assert_eq!(l.status, "Solve_Succeeded", "{criterion}: grid {k}");
        }
        let (last, before) = (&levels[levels.len() - 1], &levels[levels.len() - 2]);
        let change = (last.objective - before.objective).abs() / last.objective.abs();
        println!(
            "{criterion}: N = {}, last change {change:.2e}",
            last.intervals
        );
        // The folder holds the finest solution.
        assert_eq!(f.tau.len(), last.intervals, "{criterion}");
        assert!((f.objective - last.objective).abs() <= 1e-12 * last.objective.abs());
        assert!(change < 1e-2 || levels.len() > 6, "{criterion}: {change:e}");
    }
}

/// A relative change that is not positive is a bad command line (exit 2), refused before
/// anything is solved.
#[test]
fn a_bad_refine_tolerance_is_refused_before_solving() {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/two_link_arm.toml");
    for tol in ["0", "-1e-3", "nan", "inf"] {
        let o = Command::new(env!("CARGO_BIN_EXE_dmocc"))
            .args(["compare", scenario.to_str().unwrap(), "--quiet"])
            .arg(format!("--refine={tol}"))
            .args(["--out", "/nonexistent/never-written"])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "--refine {tol}: {stderr}");
        assert!(stderr.contains("--refine"), "{stderr}");
    }
}
