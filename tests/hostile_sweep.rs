//! Hostile input and faults, sweeps: grid sizes and values checked before anything runs;
//! workers that die with their sweep (SIGKILL, SIGTERM); a point locked while solved;
//! interrupted multi-starts solved again; shards run at once into one folder (the Slurm
//! array example, under GNU parallel when installed) and `--merge` rebuilding the summary.
mod hostile_common;
use hostile_common::*;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

#[test]
fn grids_are_checked_before_running() {
    let dir = fresh("grids");
    let s = finger_path();
    let s = s.to_str().unwrap();
    let mut many = vec!["sweep", s, "--out", "o"];
    for _ in 0..64 {
        many.extend(["--vary", "T=1,2"]);
    }
    let cases: Vec<Vec<&str>> = vec![
        many,
        vec![
            "sweep",
            s,
            "--out",
            "o",
            "--vary",
            "T=0.5:1.5:1000000000000",
        ],
        vec!["sweep", s, "--out", "o", "--vary", "T=1:inf:2"],
        vec!["sweep", s, "--out", "o", "--vary", "T=nan:1:2"],
        vec!["sweep", s, "--out", "o", "--vary", "T=1,inf"],
        vec![
            "sweep",
            s,
            "--out",
            "o",
            "--vary",
            "T=0.5:1.5:400",
            "--vary",
            "N=10:20:400",
        ],
    ];
    for args in &cases {
        let o = run_in(&dir, args);
        assert_eq!(
            code(&o),
            Some(2),
            "{:?}: {}",
            &args[..6.min(args.len())],
            err(&o)
        );
        assert!(!dir.join("o").exists(), "ran anyway");
    }
}

#[test]
fn malformed_vary_values_exit_2_with_the_form_expected() {
    // Not of the form PATH=VALUES: no `=`, no path before it, no values after it. Each is
    // a bad command line (2), whatever else is given, and says what form is expected; a
    // well-formed value with a path the scenario cannot have stays bad input (1,
    // cli_sweep's a_bad_path_fails_with_exit_1_naming_it).
    let dir = fresh("vary_form");
    let s = finger_path();
    let s = s.to_str().unwrap();
    for (vary, why) in [
        ("=1", "no parameter path before `=`"),
        ("=", "no parameter path before `=`"),
        (" =1,2", "no parameter path before `=`"),
        ("=0.5:1.5:3", "no parameter path before `=`"),
        ("T", "no `=`"),
        ("time.duration", "no `=`"),
        ("T=", "no values after `=`"),
        ("T= ", "no values after `=`"),
        ("T=,", "no values after `=`"),
        ("T=::", "no values after `=`"),
    ] {
        let o = run_in(&dir, &["sweep", s, "--out", "o", "--vary", vary]);
        let e = err(&o);
        assert_eq!(code(&o), Some(2), "--vary {vary:?}: {e}");
        assert!(
            e.contains(&format!("--vary `{vary}`: {why}")),
            "{vary:?}: {e}"
        );
        assert!(
            e.contains("expected PATH=A:B:K or PATH=V1,V2,... (e.g. --vary T=0.5,1.0)"),
            "{vary:?}: {e}"
        );
        assert!(!dir.join("o").exists(), "ran anyway");
    }
    // The form is checked before any path: a malformed value beside a bad path is 2.
    let o = run_in(
        &dir,
        &[
            "sweep",
            s,
            "--out",
            "o",
            "--vary",
            "target.w=1",
            "--vary",
            "=1",
        ],
    );
    assert_eq!(code(&o), Some(2), "{}", err(&o));
    // A well-formed value with a malformed path is still bad input.
    let o = run_in(&dir, &["sweep", s, "--out", "o", "--vary", "joints[x].a=1"]);
    assert_eq!(code(&o), Some(1), "{}", err(&o));
    assert!(!dir.join("o").exists(), "ran anyway");
}

/// The pids of the `dmocc solve` processes whose command line mentions `marker`.
fn workers(marker: &str) -> Vec<u32> {
    let mut pids = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let cmd = std::fs::read(e.path().join("cmdline")).unwrap_or_default();
        let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
        // A zombie has an empty command line.
        if cmd.contains(" solve ") && cmd.contains(marker) {
            pids.push(pid);
        }
    }
    pids
}

/// Waits (at most `limit`) until `f` holds.
fn wait_for(limit: Duration, mut f: impl FnMut() -> bool) -> bool {
    let start = Instant::now();
    while start.elapsed() < limit {
        if f() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    f()
}

/// A sweep of slow points (min_jerk at N = 400 takes minutes) in the background.
fn slow_sweep(dir: &Path, out: &str, jobs: &str) -> Child {
    Command::new(EXE)
        .current_dir(dir)
        .args([
            "sweep",
            finger_path().to_str().unwrap(),
            "--criterion",
            "min_jerk",
        ])
        .args([
            "--vary",
            "N=400,401",
            "--vary",
            "solver.starts=1",
            "--jobs",
            jobs,
            "--quiet",
            "--out",
            out,
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

#[test]
fn workers_die_with_their_sweep_and_points_are_locked() {
    let dir = fresh("kill");
    for (signal, out) in [("-KILL", "killed_sweep"), ("-TERM", "termed_sweep")] {
        let mut sweep = slow_sweep(&dir, out, "2");
        assert!(
            wait_for(Duration::from_secs(60), || workers(out).len() == 2),
            "{signal}: the workers did not start"
        );
        // A second sweep into the same folder finds both points busy and leaves them.
        let o = run_in(
            &dir,
            &[
                "sweep",
                finger_path().to_str().unwrap(),
                "--criterion",
                "min_jerk",
                "--vary",
                "N=400,401",
                "--vary",
                "solver.starts=1",
                "--quiet",
                "--out",
                out,
            ],
        );
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert_eq!(stdout.matches("busy").count(), 3, "{stdout}");
        assert_eq!(code(&o), Some(7), "{stdout}");
        assert_eq!(workers(out).len(), 2, "the second sweep started a solver");
        let killed = Command::new("kill")
            .args([signal, &sweep.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let status = sweep.wait().unwrap();
        if signal == "-TERM" {
            assert_eq!(
                status.code(),
                Some(7),
                "a terminated sweep reports an interruption"
            );
        }
        assert!(
            wait_for(Duration::from_secs(45), || workers(out).is_empty()),
            "{signal}: workers still running: {:?}",
            workers(out)
        );
        // Each worker wrote its last iterate as interrupted.
        let points: Vec<_> = std::fs::read_dir(dir.join(out).join("points"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        assert_eq!(points.len(), 2);
        for p in points {
            let f = dmocc::report::SolutionFile::read(&p.join("solution.json")).unwrap();
            assert_eq!(f.status, "User_Requested_Stop", "{signal} {}", p.display());
        }
    }
}

/// A quick grid: 6 points at N = 10, one start each.
fn quick() -> Vec<&'static str> {
    vec![
        "--vary",
        "N=10",
        "--vary",
        "target.z=0.03:0.05:3",
        "--vary",
        "T=0.8,1.0",
        "--vary",
        "solver.starts=1",
    ]
}

#[test]
fn interrupted_multi_starts_are_solved_again() {
    let dir = fresh("interrupted");
    let s = finger_path();
    let mut args = vec![
        "sweep",
        s.to_str().unwrap(),
        "--quiet",
        "--out",
        "o",
        "--vary",
        "N=10",
    ];
    args.extend(["--vary", "solver.starts=2"]);
    let o = run_in(&dir, &args);
    assert_eq!(code(&o), Some(0), "{}", err(&o));
    // Mark the solved point's multi-start as interrupted, as a stop after 1 of 2 starts
    // writes it.
    let point = std::fs::read_dir(dir.join("o/points"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let file = point.join("solution.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    assert_eq!(v["status"], "Solve_Succeeded");
    v["starts"]["interrupted"] = serde_json::Value::Bool(true);
    std::fs::write(&file, v.to_string()).unwrap();
    let o = run_in(&dir, &args);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("skipped 0 already solved; 1 to solve"),
        "{stdout}"
    );
    let f = dmocc::report::SolutionFile::read(&file).unwrap();
    assert!(!f.starts.interrupted && f.starts.tried == 2);
    // Solved now: a third run skips it.
    let o = run_in(&dir, &args);
    assert!(String::from_utf8_lossy(&o.stdout).contains("skipped 1 already solved"));
}

/// Whether GNU parallel is installed.
fn have_parallel() -> bool {
    Command::new("parallel")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

#[test]
fn shards_started_at_once_share_one_folder() {
    let dir = fresh("shards");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/slurm/sweep_array.sh");
    let vary = quick().join(" ");
    let env = [
        ("DMOCC", EXE.to_string()),
        ("SCENARIO", finger_path().display().to_string()),
        ("OUT", "o".to_string()),
        ("VARY", vary),
    ];
    let shards = 3;
    if have_parallel() {
        // The Slurm array's command lines, one task per shard, all at once.
        let mut cmd = Command::new("parallel");
        cmd.current_dir(&dir).args(["-j", "3", "--halt", "never"]);
        cmd.arg(format!(
            "SLURM_ARRAY_TASK_ID={{}} SLURM_ARRAY_TASK_COUNT={shards} bash {}",
            script.display()
        ));
        cmd.arg(":::").args((0..shards).map(|i| i.to_string()));
        for (k, v) in &env {
            cmd.env(k, v);
        }
        let o = cmd.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    } else {
        let children: Vec<Child> = (0..shards)
            .map(|i| {
                let mut cmd = Command::new("bash");
                cmd.current_dir(&dir)
                    .arg(&script)
                    .env("SLURM_ARRAY_TASK_ID", i.to_string())
                    .env("SLURM_ARRAY_TASK_COUNT", shards.to_string())
                    .stdout(Stdio::null());
                for (k, v) in &env {
                    cmd.env(k, v);
                }
                cmd.spawn().unwrap()
            })
            .collect();
        for mut c in children {
            assert!(c.wait().unwrap().success());
        }
    }
    let summary = std::fs::read_to_string(dir.join("o/summary.csv")).unwrap();
    let rows: Vec<&str> = summary.lines().skip(1).collect();
    assert_eq!(rows.len(), 6, "{summary}");
    assert!(
        rows.iter().all(|r| r.contains(",Solve_Succeeded,0,")),
        "{summary}"
    );
    // Each shard's own file holds its rows solved and the others' as it saw them.
    for i in 1..=shards {
        let own = std::fs::read_to_string(dir.join(format!("o/summary.shard-{i}-of-{shards}.csv")))
            .unwrap();
        for (k, row) in own.lines().skip(1).enumerate() {
            if k % shards == i - 1 {
                assert!(row.contains("Solve_Succeeded"), "shard {i}: {row}");
            }
        }
    }
    // Every point was solved once: one warm-start line in each log.
    for e in std::fs::read_dir(dir.join("o/points")).unwrap() {
        let log = std::fs::read_to_string(e.unwrap().path().join("solve.log")).unwrap();
        assert_eq!(log.matches("# warm start:").count(), 1, "{log}");
    }
    // --merge rebuilds the same summary from the folders.
    std::fs::remove_file(dir.join("o/summary.csv")).unwrap();
    let o = run_in(&dir, &["sweep", "--merge", "o"]);
    assert_eq!(code(&o), Some(0), "{}", err(&o));
    assert_eq!(
        std::fs::read_to_string(dir.join("o/summary.csv")).unwrap(),
        summary
    );
    // A folder that is no sweep is bad input.
    let o = run_in(&dir, &["sweep", "--merge", "."]);
    assert_eq!(code(&o), Some(1), "{}", err(&o));
}

/// Two unsharded sweeps started at once into one folder: a point is never solved by both at
/// once (the point locks), a point the other sweep has solved meanwhile is taken as it is,
/// and the summary the last one leaves lists every point solved, whichever process solved
/// it (it is rebuilt from the point folders under the summary lock).
#[test]
fn concurrent_unsharded_sweeps_leave_one_complete_summary() {
    let dir = fresh("concurrent_unsharded");
    let s = finger_path();
    let mut args = vec!["sweep", s.to_str().unwrap(), "--out", "o", "--jobs", "1"];
    args.extend(quick());
    let children: Vec<Child> = (0..2)
        .map(|_| {
            Command::new(EXE)
                .current_dir(&dir)
                .args(&args)
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .unwrap()
        })
        .collect();
    // 0, or 7 (interrupted) for a sweep that found a point busy in the other one.
    for mut c in children {
        let code = c.wait().unwrap().code();
        assert!(matches!(code, Some(0) | Some(7)), "exit {code:?}");
    }
    let summary = std::fs::read_to_string(dir.join("o/summary.csv")).unwrap();
    let rows: Vec<&str> = summary.lines().skip(1).collect();
    assert_eq!(rows.len(), 6, "{summary}");
    assert!(
        rows.iter().all(|r| r.contains(",Solve_Succeeded,0,")),
        "{summary}"
    );
}
