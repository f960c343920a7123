//! End-to-end tests of `dmocc sweep`: a 2x2 grid with two worker processes, the summary,
//! reruns that skip solved points, shards that cover the grid once, and bad paths.
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::SystemTime;

const EXE: &str = env!("CARGO_BIN_EXE_dmocc");

/// The index-finger scenario at N = 10 with one start, written into a fresh folder.
fn setup(name: &str) -> (PathBuf, PathBuf) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("cli_sweep_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/index_finger.toml"
    ))
    .unwrap()
    .replacen("intervals = 50", "intervals = 10", 1)
    .replacen("starts = 8", "starts = 1", 1);
    let file = dir.join("finger.toml");
    std::fs::write(&file, text).unwrap();
    (dir, file)
}

fn sweep(file: &Path, out: &Path, extra: &[&str]) -> Output {
    Command::new(EXE)
        .arg("sweep")
        .arg(file)
        .args(["--vary", "target.z=0.035:0.045:2", "--vary", "T=0.9,1.0"])
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// The point folders.
fn points(out: &Path) -> BTreeSet<String> {
    match std::fs::read_dir(out.join("points")) {
        Ok(r) => r
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .collect(),
        Err(_) => BTreeSet::new(),
    }
}

/// summary.csv as (header, rows of cells).
fn summary(out: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let mut lines = text.lines();
    let split = |l: &str| l.split(',').map(str::to_string).collect::<Vec<_>>();
    let header = split(lines.next().unwrap());
    (header, lines.map(split).collect())
}

fn mtimes(out: &Path) -> Vec<(String, SystemTime)> {
    points(out)
        .into_iter()
        .flat_map(|p| {
            ["scenario.toml", "solution.json", "trajectory.csv"].map(|f| {
                let path = out.join("points").join(&p).join(f);
                let m = std::fs::metadata(&path).unwrap().modified().unwrap();
                (path.display().to_string(), m)
            })
        })
        .collect()
}

#[test]
fn two_by_two_grid_with_two_jobs_then_a_rerun_skips_everything() {
    let (dir, file) = setup("grid");
    let out = dir.join("out");
    let o = sweep(&file, &out, &["--jobs", "2"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let folders = points(&out);
    assert_eq!(folders.len(), 4, "{folders:?}");
    for p in &folders {
        for f in ["scenario.toml", "solution.json", "trajectory.csv"] {
            assert!(out.join("points").join(p).join(f).exists(), "{p}/{f}");
        }
    }
    assert!(folders.contains("000_target.z=0.035_T=0.9"), "{folders:?}");
    assert!(folders.contains("003_target.z=0.045_T=1"), "{folders:?}");
    // The point's scenario is the overridden file.
    let s =
        std::fs::read_to_string(out.join("points/001_target.z=0.035_T=1/scenario.toml")).unwrap();
    let t: toml::Table = toml::from_str(&s).unwrap();
    assert_eq!(t["time"]["duration"].as_float(), Some(1.0));
    assert_eq!(t["time"]["intervals"].as_integer(), Some(10));
    assert_eq!(t["target"]["position"][2].as_float(), Some(0.035));

    let (header, rows) = summary(&out);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert_eq!(rows.len(), 4);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r[col("index")], i.to_string());
        assert_eq!(r[col("status")], "Solve_Succeeded", "{r:?}");
        assert_eq!(r[col("exit_code")], "0");
        let objective: f64 = r[col("objective")].parse().unwrap();
        assert!(objective.is_finite() && objective > 0.0, "{objective}");
        let effort: f64 = r[col("min_effort")].parse().unwrap();
        assert!(
            (effort - objective).abs() <= 1e-12 * objective,
            "{effort} {objective}"
        );
        let iterations: usize = r[col("iterations")].parse().unwrap();
        assert!(iterations > 0);
        assert!(r[col("solve_seconds")].parse::<f64>().unwrap() >= 0.0);
        // The quality verdict of the point's solution.json.
        let f = dmocc::report::SolutionFile::read(
            &out.join("points")
                .join(&r[col("label")])
                .join("solution.json"),
        )
        .unwrap();
        let resolved = f.quality.as_ref().unwrap().resolved;
        assert_eq!(r[col("resolved")] == "yes", resolved, "{r:?}");
        assert!(
            resolved || r[col("resolved")].starts_with("no: balance"),
            "{r:?}"
        );
    }
    // The first two points (one per worker) start from the default guess, the others from
    // the nearest solved point.
    let warm: Vec<&str> = rows.iter().map(|r| r[col("warm_start")].as_str()).collect();
    assert_eq!(&warm[..2], ["", ""], "{warm:?}");
    for w in &warm[2..] {
        assert!(folders.contains(*w), "{warm:?}");
    }
    eprintln!("warm starts: {warm:?}");
    assert_eq!(
        rows.iter()
            .map(|r| r[col("target.z")].as_str())
            .collect::<Vec<_>>(),
        ["0.035", "0.035", "0.045", "0.045"]
    );
    assert_eq!(
        rows.iter()
            .map(|r| r[col("T")].as_str())
            .collect::<Vec<_>>(),
        ["0.9", "1", "0.9", "1"]
    );
    eprintln!("first run:\n{}", text(&o));

    // A rerun skips every point and touches none of their files.
    let before = mtimes(&out);
    let o = sweep(&file, &out, &["--jobs", "2"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        text(&o).contains("skipped 4 already solved"),
        "{}",
        text(&o)
    );
    assert_eq!(mtimes(&out), before);
    assert_eq!(summary(&out).1.len(), 4);

    // A changed scenario is solved again.
    let changed = std::fs::read_to_string(&file)
        .unwrap()
        .replacen("tol = 1e-8", "tol = 1e-7", 1);
    std::fs::write(&file, changed).unwrap();
    let o = sweep(&file, &out, &["--jobs", "2", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        text(&o).contains("skipped 0 already solved"),
        "{}",
        text(&o)
    );
}

#[test]
fn shards_cover_the_grid_exactly_once() {
    let (dir, file) = setup("shards");
    let out = dir.join("out");
    let o1 = sweep(&file, &out, &["--shard", "1/2"]);
    assert_eq!(o1.status.code(), Some(0), "{}", text(&o1));
    let first = points(&out);
    assert_eq!(
        first,
        ["000_target.z=0.035_T=0.9", "002_target.z=0.045_T=0.9"]
            .map(String::from)
            .into()
    );
    let o2 = sweep(&file, &out, &["--shard", "2/2"]);
    assert_eq!(o2.status.code(), Some(0), "{}", text(&o2));
    let all = points(&out);
    assert_eq!(all.len(), 4);
    assert!(first.is_subset(&all));
    // The second shard skipped nothing: the first shard's points are not its own.
    assert!(
        text(&o2).contains("skipped 0 already solved"),
        "{}",
        text(&o2)
    );
    // After both shards the summary is complete.
    let (header, rows) = summary(&out);
    let status = header.iter().position(|h| h == "status").unwrap();
    assert_eq!(rows.len(), 4);
    assert!(
        rows.iter().all(|r| r[status] == "Solve_Succeeded"),
        "{rows:?}"
    );
    let bad = Command::new(EXE)
        .arg("sweep")
        .arg(&file)
        .args(["--vary", "T=1", "--shard", "3/2"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn a_bad_path_fails_with_exit_1_naming_it() {
    let (dir, file) = setup("bad_path");
    let out = dir.join("out");
    for (vary, named) in [
        ("target.w=0.1,0.2", "target.w"),
        ("joints[7].bounds_deg[1]=90,100", "joints[7].bounds_deg[1]"),
        ("time.intervals=10.5,11", "time.intervals"),
        ("joints[x].bounds_deg=1", "joints[x].bounds_deg"),
    ] {
        let o = Command::new(EXE)
            .arg("sweep")
            .arg(&file)
            .args(["--vary", vary, "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1), "{vary}: {}", text(&o));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(named), "{vary}: {err}");
        assert!(err.contains("finger.toml"), "{vary}: {err}");
        assert!(points(&out).is_empty());
    }
}

#[test]
fn an_interrupted_sweep_keeps_its_summary_and_the_iterate() {
    let (dir, file) = setup("interrupt");
    let slow = std::fs::read_to_string(&file)
        .unwrap()
        .replacen("intervals = 10", "intervals = 800", 1)
        .replacen("name = \"min_effort\"", "name = \"min_jerk\"", 1);
    std::fs::write(&file, slow).unwrap();
    let out = dir.join("out");
    let t0 = std::time::Instant::now();
    let child = Command::new(EXE)
        .arg("sweep")
        .arg(&file)
        .args(["--vary", "T=1.0,1.1", "--jobs", "1", "--out"])
        .arg(&out)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    eprintln!(
        "sweep stopped {:.3} s after the start (SIGINT at 1.5 s)\n{}",
        t0.elapsed().as_secs_f64(),
        text(&o)
    );
    assert_eq!(o.status.code(), Some(7), "{}", text(&o));
    let (header, rows) = summary(&out);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0][col("status")], "User_Requested_Stop");
    assert_eq!(rows[0][col("exit_code")], "7");
    assert_eq!(rows[1][col("status")], "pending");
    let point = out
        .join("points")
        .join(points(&out).into_iter().next().unwrap());
    let f = dmocc::report::SolutionFile::read(&point.join("solution.json")).unwrap();
    assert_eq!(f.status, "User_Requested_Stop");
    assert_eq!((f.u.len(), f.tau.len()), (801, 800));
    assert_eq!(points(&out).len(), 1);
    for d in [&out, &point] {
        for e in std::fs::read_dir(d).unwrap() {
            let name = e.unwrap().file_name().to_string_lossy().to_string();
            assert!(!name.contains(".tmp"), "leftover {name}");
        }
    }
}
