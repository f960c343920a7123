//! `--jobs K`: multi-starts solved by worker processes give the serial result bit for
//! bit (apart from timings), stop early by the documented rule, and handle signals and
//! failed workers as the serial path does.
use dmocc::report::SolutionFile;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const EXE: &str = env!("CARGO_BIN_EXE_dmocc");

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name)
}

/// A fresh folder for one test.
fn fresh(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("cli_jobs_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(args: &[&str]) -> Output {
    Command::new(EXE).args(args).output().unwrap()
}

fn text(o: &Output) -> String {
    format!(
        "stdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// solution.json as JSON without its timing (`solve_seconds`).
fn untimed(path: &Path) -> Value {
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("solve_seconds");
    v
}

/// The two-link arm at N = 20 (a few hundredths of a second per start).
fn arm_solve(out: &Path, extra: &[&str]) -> Output {
    let s = scenario("two_link_arm.toml");
    let mut args = vec![
        "solve",
        s.to_str().unwrap(),
        "--intervals",
        "20",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(extra);
    run(&args)
}

#[test]
fn parallel_starts_give_the_serial_solution_bit_for_bit() {
    let dir = fresh("same");
    let (serial, parallel) = (dir.join("serial"), dir.join("parallel"));
    for (out, jobs) in [(&serial, "1"), (&parallel, "2")] {
        let o = arm_solve(out, &["--starts", "5", "--no-early-stop", "--jobs", jobs]);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    }
    let a = untimed(&serial.join("solution.json"));
    assert_eq!(a["starts"]["tried"], 5);
    assert_eq!(a, untimed(&parallel.join("solution.json")));

    // compare: criteria x starts spread over the workers, each criterion's file the
    // serial one.
    let s = scenario("two_link_arm.toml");
    for (out, jobs) in [(&serial, "1"), (&parallel, "3")] {
        let o = run(&[
            "compare",
            s.to_str().unwrap(),
            "--criteria",
            "min_torque_change,min_effort",
            "--intervals",
            "20",
            "--starts",
            "3",
            "--no-early-stop",
            "--jobs",
            jobs,
            "--quiet",
            "--out",
            out.join("compare").to_str().unwrap(),
        ]);
        assert!(matches!(o.status.code(), Some(0 | 10)), "{}", text(&o));
    }
    for c in ["min_torque_change", "min_effort"] {
        let f = |d: &Path| untimed(&d.join("compare").join(c).join("solution.json"));
        assert_eq!(f(&serial)["starts"]["tried"], 3, "{c}");
        assert_eq!(f(&serial), f(&parallel), "{c}");
    }
}

/// Whether the early-stop rule holds on the first `k` objectives: at least `agree` of
/// them within 1e-8 relative of their best.
fn agree(objectives: &[Option<f64>], agree: usize) -> bool {
    let best = objectives
        .iter()
        .flatten()
        .copied()
        .fold(f64::INFINITY, f64::min);
    objectives
        .iter()
        .flatten()
        .filter(|o| (*o - best).abs() <= 1e-8 * best.abs())
        .count()
        >= agree
}

#[test]
fn a_multi_start_stops_early_when_enough_starts_agree() {
    let dir = fresh("early");
    for (agree_k, jobs) in [("3", "1"), ("3", "2"), ("2", "2")] {
        let out = dir.join(format!("agree{agree_k}_jobs{jobs}"));
        let o = arm_solve(
            &out,
            &["--starts", "7", "--early-stop", agree_k, "--jobs", jobs],
        );
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
        let f = SolutionFile::read(&out.join("solution.json")).unwrap();
        let k: usize = agree_k.parse().unwrap();
        let tried = f.starts.tried;
        assert!(tried < 7, "no early stop: {:?}", f.starts);
        // The rule holds at the stop and at no earlier start.
        assert!(agree(&f.starts.objectives, k), "{:?}", f.starts);
        assert!(
            !agree(&f.starts.objectives[..tried - 1], k),
            "{:?}",
            f.starts
        );
        assert!(f.quality.as_ref().unwrap().resolved);
        let why = f.starts.stopped_early.clone().expect("the reason");
        assert!(
            why.contains(&format!("{} of 7 starts not tried", 7 - tried)),
            "{why}"
        );
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(stdout.contains("early stop: "), "{stdout}");
    }
    // The same result in one process and with workers.
    assert_eq!(
        untimed(&dir.join("agree3_jobs1/solution.json")),
        untimed(&dir.join("agree3_jobs2/solution.json"))
    );
    // Off by the flag: every start.
    let out = dir.join("off");
    let o = arm_solve(&out, &["--starts", "7", "--no-early-stop", "--jobs", "2"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let f = SolutionFile::read(&out.join("solution.json")).unwrap();
    assert_eq!(f.starts.tried, 7);
    assert_eq!(f.starts.stopped_early, None);
}

/// The pids of the live `dmocc solve-start` workers whose command line names `marker`.
fn workers(marker: &str) -> Vec<(u32, String)> {
    let mut out = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let Ok(cmd) = std::fs::read(e.path().join("cmdline")) else {
            continue;
        };
        let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
        let state = std::fs::read_to_string(e.path().join("stat")).unwrap_or_default();
        let zombie = state
            .rsplit(')')
            .next()
            .is_some_and(|s| s.trim_start().starts_with('Z'));
        if cmd.contains("solve-start") && cmd.contains(marker) && !zombie {
            out.push((pid, cmd));
        }
    }
    out
}

/// Waits until `cond` holds (polling), at most `limit`.
fn wait_for(limit: Duration, mut cond: impl FnMut() -> bool) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < limit {
        if cond() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    cond()
}

/// The finger's min_jerk at N (about 2 s per start at N = 100 and 4 s at N = 200), with
/// `starts` starts and two workers, its scenario file copied into `dir` so that the
/// workers' command lines name this test's folder.
fn slow_solve(dir: &Path, n: &str, starts: &str) -> Child {
    let file = dir.join("finger.toml");
    std::fs::copy(scenario("index_finger.toml"), &file).unwrap();
    Command::new(EXE)
        .arg("solve")
        .arg(&file)
        .args([
            "--criterion",
            "min_jerk",
            "--intervals",
            n,
            "--starts",
            starts,
        ])
        .args(["--no-early-stop", "--jobs", "2", "--quiet", "--out"])
        .arg(dir.join("out"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

#[test]
fn a_terminated_or_killed_parent_takes_its_workers_along() {
    for signal in ["-TERM", "-KILL"] {
        let dir = fresh(&format!("signal{signal}"));
        let marker = dir.to_string_lossy().to_string();
        let child = slow_solve(&dir, "200", "4");
        assert!(
            wait_for(Duration::from_secs(20), || workers(&marker).len() == 2),
            "two workers did not start"
        );
        std::thread::sleep(Duration::from_millis(500));
        let sent = Instant::now();
        let kill = Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(kill.success());
        let o = child.wait_with_output().unwrap();
        eprintln!(
            "{signal}: parent gone {:.2} s after the signal",
            sent.elapsed().as_secs_f64()
        );
        assert!(
            wait_for(Duration::from_secs(20), || workers(&marker).is_empty()),
            "{signal}: workers left running: {:?}",
            workers(&marker)
        );
        if signal == "-TERM" {
            // The parent stopped its workers and wrote what they had, as interrupted.
            assert_eq!(o.status.code(), Some(7), "{}", text(&o));
            let f = SolutionFile::read(&dir.join("out/solution.json")).unwrap();
            assert!(f.starts.interrupted, "{:?}", f.starts);
            assert!(f.starts.tried >= 1 && f.starts.tried <= 4, "{:?}", f.starts);
            // The best start's status: the interrupted one's, or that of a start that
            // finished before the signal (the interruption is recorded either way).
            assert!(
                f.status == "User_Requested_Stop" || f.status == "Solve_Succeeded",
                "{}",
                f.status
            );
        }
    }
}

#[test]
fn a_dead_worker_is_a_failed_start() {
    let dir = fresh("dead");
    let marker = dir.to_string_lossy().to_string();
    let child = slow_solve(&dir, "100", "3");
    let mut victim = None;
    assert!(
        wait_for(Duration::from_secs(20), || {
            victim = workers(&marker)
                .into_iter()
                .find(|(_, cmd)| cmd.contains("--start 1 "));
            victim.is_some()
        }),
        "start 1's worker did not start"
    );
    let (pid, _) = victim.unwrap();
    assert!(Command::new("kill")
        .args(["-KILL", &pid.to_string()])
        .status()
        .unwrap()
        .success());
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("start 2 failed"), "{}", text(&o));
    // The other starts count; the failed one is tried and has no objective.
    let f = SolutionFile::read(&dir.join("out/solution.json")).unwrap();
    assert_eq!(f.starts.tried, 3, "{:?}", f.starts);
    assert_eq!(f.starts.objectives[1], None, "{:?}", f.starts);
    assert!(f.starts.objectives[0].is_some() && f.starts.objectives[2].is_some());
    assert!(!f.starts.interrupted);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
}
