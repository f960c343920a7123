//! End-to-end tests of `dmocc solve`: exit codes of success and failures, the last iterate
//! written with its status, and Ctrl-C as a clean stop.
use dmocc::report::SolutionFile;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const EXE: &str = env!("CARGO_BIN_EXE_dmocc");

/// The index-finger scenario with `(from, to)` text replacements applied.
fn finger(replacements: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/index_finger.toml"
    ))
    .unwrap();
    for (from, to) in replacements {
        assert!(text.contains(from), "the scenario has no `{from}`");
        text = text.replacen(from, to, 1);
    }
    text
}

/// A fresh folder for one test.
fn fresh(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("cli_solve_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes the scenario into `dir` and runs `dmocc solve` on it with `--out dir/out`.
fn solve(dir: &Path, text: &str, extra: &[&str]) -> Output {
    let file = dir.join("scenario.toml");
    std::fs::write(&file, text).unwrap();
    Command::new(EXE)
        .arg("solve")
        .arg(&file)
        .arg("--out")
        .arg(dir.join("out"))
        .arg("--quiet")
        .args(extra)
        .output()
        .unwrap()
}

/// The exit code documented for an Ipopt status name.
fn documented_code(status: &str) -> i32 {
    match status {
        "Solve_Succeeded" => 0,
        "Solved_To_Acceptable_Level" => 3,
        "Infeasible_Problem_Detected" => 4,
        "Maximum_Iterations_Exceeded" | "Maximum_CpuTime_Exceeded" => 5,
        "Restoration_Failed"
        | "Search_Direction_Becomes_Too_Small"
        | "Diverging_Iterates"
        | "Error_In_Step_Computation" => 6,
        "User_Requested_Stop" => 7,
        "Invalid_Number_Detected" => 8,
        _ => 9,
    }
}

/// Every array of the solution file has its full length and finite values.
fn assert_complete(f: &SolutionFile) {
    assert_eq!(f.t.len(), f.n + 1);
    assert_eq!(f.u.len(), f.n + 1);
    assert_eq!(f.tau.len(), f.n);
    assert_eq!(f.tip.len(), f.n + 1);
    assert_eq!(f.momentum.len(), f.n + 1);
    assert_eq!(f.kinetic_energy.len(), f.n + 1);
    for row in f.u.iter().chain(&f.tau) {
        assert_eq!(row.len(), f.joints.len());
        assert!(row.iter().all(|x| x.is_finite()), "{row:?}");
    }
    for row in &f.tip {
        assert_eq!(row.len(), 3);
        assert!(row.iter().all(|x| x.is_finite()), "{row:?}");
    }
    assert!(f.objective.is_finite());
}

/// No temporary files (`.name.tmpPID`) left in the folder.
fn assert_no_temp_files(dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().to_string();
        assert!(!name.contains(".tmp"), "leftover temporary file {name}");
    }
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

#[test]
fn success_exits_0() {
    let dir = fresh("success");
    let o = solve(
        &dir,
        &finger(&[
            ("intervals = 50", "intervals = 10"),
            ("starts = 8", "starts = 1"),
        ]),
        &[],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let f = SolutionFile::read(&dir.join("out/solution.json")).unwrap();
    assert_eq!(f.status, "Solve_Succeeded");
    assert_complete(&f);
    assert!(dir.join("out/trajectory.csv").exists());
    assert_no_temp_files(&dir.join("out"));
}

#[test]
fn maximum_iterations_exits_5_and_writes_the_iterate() {
    let dir = fresh("max_iter");
    let o = solve(
        &dir,
        &finger(&[
            ("intervals = 50", "intervals = 10"),
            ("starts = 8", "starts = 1"),
            ("max_iter = 3000", "max_iter = 2"),
        ]),
        &[],
    );
    assert_eq!(o.status.code(), Some(5), "{}", stderr(&o));
    let f = SolutionFile::read(&dir.join("out/solution.json")).unwrap();
    assert_eq!(f.status, "Maximum_Iterations_Exceeded");
    assert_eq!(f.iterations, 2);
    assert_complete(&f);
    assert_no_temp_files(&dir.join("out"));
}

#[test]
fn infeasible_problem_exits_with_its_status_code() {
    // Torques of 1e-6 N m cannot hold the finger against gravity.
    let dir = fresh("infeasible");
    let o = solve(
        &dir,
        &finger(&[
            ("intervals = 50", "intervals = 10"),
            ("starts = 8", "starts = 1"),
            (
                "torque_bounds = [-1.0, 1.0]",
                "torque_bounds = [-1e-6, 1e-6]",
            ),
        ]),
        &[],
    );
    let f = SolutionFile::read(&dir.join("out/solution.json")).unwrap();
    let code = o.status.code().unwrap();
    eprintln!("infeasible: status {} exit {code}", f.status);
    assert_ne!(code, 0);
    assert_eq!(code, documented_code(&f.status), "status {}", f.status);
    assert_complete(&f);
}

#[test]
fn malformed_scenario_exits_1_naming_the_file() {
    let dir = fresh("malformed");
    let o = solve(
        &dir,
        &finger(&[("intervals = 50", "intervals = \"fifty\"")]),
        &[],
    );
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("scenario.toml"), "{err}");
    assert!(err.contains("intervals"), "{err}");
    assert!(!dir.join("out/solution.json").exists());
}

#[test]
fn bad_command_line_exits_2() {
    let o = Command::new(EXE)
        .args(["solve", "--no-such-option"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = Command::new(EXE).arg("no-such-command").output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = Command::new(EXE).arg("--help").output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    let help = String::from_utf8_lossy(&o.stdout);
    for line in [
        "4  Infeasible_Problem_Detected",
        "5  Maximum_Iterations_Exceeded",
        "6  Restoration_Failed",
        "7  User_Requested_Stop",
        "8  Invalid_Number_Detected",
    ] {
        assert!(help.contains(line), "--help lacks `{line}`");
    }
}

#[test]
fn ctrl_c_stops_cleanly_and_writes_the_iterate() {
    let dir = fresh("interrupt");
    let file = dir.join("scenario.toml");
    std::fs::write(
        &file,
        finger(&[
            ("intervals = 50", "intervals = 800"),
            ("starts = 8", "starts = 1"),
            ("name = \"min_effort\"", "name = \"min_jerk\""),
        ]),
    )
    .unwrap();
    let out = dir.join("out");
    let t0 = Instant::now();
    let mut child = Command::new(EXE)
        .arg("solve")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1000));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the solve finished within 1 s: make the problem slower"
    );
    let sent = t0.elapsed();
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    let stopped = t0.elapsed();
    eprintln!(
        "SIGINT at {:.3} s, exit at {:.3} s ({:.3} s after the signal)",
        sent.as_secs_f64(),
        stopped.as_secs_f64(),
        (stopped - sent).as_secs_f64()
    );
    assert_eq!(o.status.code(), Some(7), "{}", stderr(&o));
    let f = SolutionFile::read(&out.join("solution.json")).unwrap();
    eprintln!(
        "status {}, {} iterations, objective {:e}",
        f.status, f.iterations, f.objective
    );
    assert_eq!(f.status, "User_Requested_Stop");
    assert_eq!(f.n, 800);
    assert!(f.iterations >= 1);
    assert_complete(&f);
    assert!(out.join("trajectory.csv").exists());
    assert_no_temp_files(&out);
}

/// Two copies of one SIGINT that arrive together (as `timeout -s INT` sends them: to the
/// command and to its process group) are one Ctrl-C, also while worker processes run
/// (`--jobs 2`): exit 7 with the files written, not 130 (a second signal 0.5 s or more
/// after the first still quits at once with 130).
#[test]
fn copies_of_one_signal_are_one_ctrl_c() {
    let dir = fresh("interrupt_twice");
    let file = dir.join("scenario.toml");
    std::fs::write(
        &file,
        finger(&[
            ("intervals = 50", "intervals = 800"),
            ("starts = 8", "starts = 2"),
            ("name = \"min_effort\"", "name = \"min_jerk\""),
        ]),
    )
    .unwrap();
    let run = |out: &str| {
        let mut child = Command::new(EXE)
            .arg("solve")
            .arg(&file)
            .args(["--jobs", "2", "--no-early-stop", "--quiet", "--out"])
            .arg(dir.join(out))
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(1500));
        assert!(child.try_wait().unwrap().is_none(), "finished within 1.5 s");
        let pid = child.id().to_string();
        let int = || Command::new("kill").args(["-INT", &pid]).status().unwrap();
        assert!(int().success() && int().success());
        child.wait_with_output().unwrap()
    };
    let o = run("once");
    assert_eq!(o.status.code(), Some(7), "{}", stderr(&o));
    let f = SolutionFile::read(&dir.join("once/solution.json")).unwrap();
    assert!(
        f.starts.interrupted,
        "the multi-start is marked interrupted"
    );
    assert_no_temp_files(&dir.join("once"));
}
