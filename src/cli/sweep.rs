//! `dmocc sweep`: solves a grid of parameter values, one worker process per point.
//!
//! Each point gets DIR/points/<index>_<label>/ with its scenario.toml (the overridden
//! file), solution.json, trajectory.csv and solve.log (the worker's output). Ipopt with
//! MUMPS is not thread-safe, so the points are solved by `dmocc solve` child processes.
use super::progress::{install_interrupt_handler, interrupted};
use super::{exit, status_code};
use dmocc::ipopt::Status;
use dmocc::ocp::criteria::CRITERION_NAMES;
use dmocc::report::solution_file::write_atomically;
use dmocc::report::SolutionFile;
use dmocc::scenario::overrides::{self, Override};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::{IsTerminal, Write as _};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use toml::Value;

/// Arguments of `dmocc sweep`.
#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// The scenario file (TOML).
    #[arg(required_unless_present = "merge")]
    scenario: Option<PathBuf>,
    /// A parameter and its values: PATH=A:B:K (K evenly spaced values from A to B
    /// inclusive) or PATH=V1,V2,... Repeat for a grid (the Cartesian product; the first
    /// --vary varies slowest). PATH is a scenario path such as target.position\[2\],
    /// time.duration, joints\[1\].bounds_deg\[1\], bodies\[0\].shape.radius, solver.starts;
    /// aliases: T, N, target.x, target.y, target.z.
    #[arg(long, value_name = "PATH=VALUES", required_unless_present = "merge")]
    vary: Vec<String>,
    /// Rebuild DIR/summary.csv from DIR/sweep.json and the point folders (after the
    /// shards of a cluster array job have run) and exit; nothing is solved.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["scenario", "vary", "shard"])]
    merge: Option<PathBuf>,
    /// Output folder (default out/<scenario name>/sweep).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Number of worker processes solving points in parallel (0: one per CPU).
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Solve only shard I of N (1-based): the points with index % N == I - 1.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Solve this criterion instead of the scenario's.
    #[arg(long, value_name = "NAME", value_parser = super::criterion_arg)]
    criterion: Option<String>,
    /// Do not show the progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// One varied parameter.
struct Axis {
    /// As given on the command line.
    name: String,
    /// Its values.
    values: Vec<Value>,
    /// The values' coordinates in \[0, 1\] for the nearest-neighbour warm start.
    coords: Vec<f64>,
}

/// One grid point.
struct Point {
    index: usize,
    /// Index into each axis's values.
    at: Vec<usize>,
    dir: PathBuf,
    /// The overridden scenario text.
    text: String,
}

/// A row of the summary.
#[derive(Clone, Debug, Default)]
struct Row {
    status: String,
    code: Option<u8>,
    objective: Option<f64>,
    iterations: Option<usize>,
    seconds: Option<f64>,
    criteria: BTreeMap<String, f64>,
    /// The point folder of the warm start (empty: the default guess).
    warm: String,
    /// The quality verdict: `yes`, or `no: balance 6.98 %; 96 deg/step` (empty when
    /// nothing was solved).
    resolved: String,
}

impl Row {
    fn pending() -> Row {
        Row {
            status: "pending".into(),
            ..Row::default()
        }
    }

    fn from_file(f: &SolutionFile, code: Option<u8>) -> Row {
        Row {
            // An interrupted multi-start is not solved, whatever its best start reached.
            status: if f.starts.interrupted
                && (f.status == Status::Succeeded.name()
                    || f.status == "Solved_To_Acceptable_Level")
            {
                "interrupted".to_string()
            } else {
                f.status.clone()
            },
            code: code.or_else(|| status_by_name(&f.status).map(status_code)),
            objective: Some(f.objective),
            iterations: Some(f.iterations),
            seconds: Some(f.solve_seconds),
            criteria: f.criteria.clone(),
            warm: String::new(),
            resolved: dmocc::report::quality_summary::resolution_cell(f.quality.as_ref())
                .replace(", ", "; "),
        }
    }

    fn succeeded(&self) -> bool {
        self.status == Status::Succeeded.name() || self.status == "Solved_To_Acceptable_Level"
    }
}

/// The Ipopt status with this name.
fn status_by_name(name: &str) -> Option<Status> {
    (-300..=10)
        .filter_map(Status::from_code)
        .find(|s| s.name() == name)
}

/// A number for labels and the summary: 12 significant digits, shortest form.
fn tidy(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}

fn value_text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Float(x) => format!("{}", tidy(*x)),
        v => v.to_string(),
    }
}

/// Most points of a sweep (of one axis, and of the whole grid): a sweep of more is a
/// typing error or a job for several sweeps.
pub const MAX_POINTS: usize = 100_000;

/// The number of grid points, or the error when it exceeds [`MAX_POINTS`].
fn grid_size(axes: &[Axis]) -> Result<usize, String> {
    axes.iter()
        .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
        .filter(|&n| n <= MAX_POINTS)
        .ok_or_else(|| {
            let sizes: Vec<String> = axes.iter().map(|a| a.values.len().to_string()).collect();
            format!(
                "--vary: the grid has {} points, at most {MAX_POINTS} (fix: fewer values, or several sweeps)",
                sizes.join(" x ")
            )
        })
}

/// The form of a `--vary` value, for the messages about a malformed one.
const VARY_FORM: &str = "expected PATH=A:B:K or PATH=V1,V2,... (e.g. --vary T=0.5,1.0)";

/// Splits `PATH=VALUES` into the (trimmed) path and the values' text; a value without
/// `=`, with an empty path or with no values is a malformed command line (exit 2), with
/// the form expected.
fn split_vary(arg: &str) -> Result<(&str, &str), String> {
    let bad = |why: &str| format!("--vary `{arg}`: {why}; {VARY_FORM}");
    let (name, spec) = arg.split_once('=').ok_or_else(|| bad("no `=`"))?;
    let name = name.trim();
    if name.is_empty() {
        return Err(bad("no parameter path before `=`"));
    }
    if spec.split([',', ':']).all(|s| s.trim().is_empty()) {
        return Err(bad("no values after `=`"));
    }
    Ok((name, spec))
}

/// Parses `PATH=A:B:K` or `PATH=V1,V2,...`.
fn parse_axis(arg: &str) -> Result<Axis, String> {
    let (name, spec) = split_vary(arg)?;
    let name = name.to_string();
    overrides::parse_path(&name).map_err(|e| format!("--vary {e}"))?;
    let parts: Vec<&str> = spec.split(':').collect();
    let values: Vec<Value> = if parts.len() == 3 {
        let num = |s: &str| -> Result<f64, String> {
            s.trim()
                .parse::<f64>()
                .map_err(|_| format!("--vary `{arg}`: `{s}` is not a number"))
        };
        let (a, b) = (num(parts[0])?, num(parts[1])?);
        if !(a.is_finite() && b.is_finite()) {
            return Err(format!(
                "--vary `{arg}`: the range ends must be finite numbers, got {a} and {b}"
            ));
        }
        let k: usize = parts[2]
            .trim()
            .parse()
            .ok()
            .filter(|&k| (1..=MAX_POINTS).contains(&k))
            .ok_or_else(|| {
                format!(
                    "--vary `{arg}`: the count `{}` must be 1 to {MAX_POINTS}",
                    parts[2]
                )
            })?;
        let ints = [parts[0], parts[1]]
            .iter()
            .all(|s| s.trim().parse::<i64>().is_ok());
        (0..k)
            .map(|i| {
                let x = if k == 1 {
                    a
                } else {
                    tidy(a + (b - a) * i as f64 / (k - 1) as f64)
                };
                if ints && x.fract() == 0.0 {
                    Value::Integer(x as i64)
                } else {
                    Value::Float(x)
                }
            })
            .collect()
    } else if parts.len() == 1 {
        spec.split(',')
            .filter(|s| !s.trim().is_empty())
            .map(overrides::parse_value)
            .collect()
    } else {
        return Err(format!(
            "--vary `{arg}`: a range is A:B:K (from A to B in K values)"
        ));
    };
    if values.is_empty() {
        return Err(format!("--vary `{arg}`: no values; {VARY_FORM}"));
    }
    if values.len() > MAX_POINTS {
        return Err(format!(
            "--vary `{arg}`: {} values, at most {MAX_POINTS}",
            values.len()
        ));
    }
    if let Some(x) = values.iter().find_map(|v| match v {
        Value::Float(x) if !x.is_finite() => Some(*x),
        _ => None,
    }) {
        return Err(format!("--vary `{arg}`: {x} is not a finite number"));
    }
    let nums: Option<Vec<f64>> = values
        .iter()
        .map(|v| match v {
            Value::Integer(i) => Some(*i as f64),
            Value::Float(x) => Some(*x),
            _ => None,
        })
        .collect();
    let raw = nums.unwrap_or_else(|| (0..values.len()).map(|i| i as f64).collect());
    let (lo, hi) = raw
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
            (l.min(x), h.max(x))
        });
    let coords = raw
        .iter()
        .map(|&x| if hi > lo { (x - lo) / (hi - lo) } else { 0.0 })
        .collect();
    Ok(Axis {
        name,
        values,
        coords,
    })
}

/// Parses `I/N` (1 <= I <= N).
fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("--shard `{s}`: expected I/N with 1 <= I <= N, e.g. 2/8");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if i == 0 || n == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

/// A folder-name-safe short label of a point, e.g. `target.z=0.04_T=0.5`.
fn label(axes: &[Axis], at: &[usize]) -> String {
    let joined = axes
        .iter()
        .zip(at)
        .map(|(a, &j)| {
            let key = a.name.replace('[', ".").replace(']', "");
            let s = format!("{key}={}", value_text(&a.values[j]));
            s.chars()
                .filter_map(|c| match c {
                    c if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '+' | '=' | '_') => {
                        Some(c)
                    }
                    '"' | '\'' => None,
                    _ => Some('-'),
                })
                .collect::<String>()
        })
        .collect::<Vec<_>>()
        .join("_");
    super::paths::component(&joined)
}

/// The base text: the scenario with its name made explicit and the criterion replaced.
fn base_text(text: &str, file: &Path, criterion: Option<&str>) -> Result<String, String> {
    let shown = file.display().to_string();
    let mut t: toml::Table =
        toml::from_str(text).map_err(|e| format!("{shown}: {}", e.to_string().trim_end()))?;
    if !t.contains_key("name") {
        let stem = file
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| "scenario".into());
        t.insert("name".into(), Value::String(stem));
    }
    if let Some(c) = criterion {
        let entry = t
            .entry("criterion")
            .or_insert_with(|| Value::Table(toml::Table::new()));
        if let Value::Table(ct) = entry {
            ct.remove("terms");
            ct.insert("name".into(), Value::String(c.to_string()));
        }
    }
    toml::to_string(&t).map_err(|e| format!("{shown}: {e}"))
}

/// The warm start recorded in the first line of the point's solve.log.
fn warm_on_disk(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("solve.log"))
        .ok()
        .and_then(|t| {
            t.lines()
                .next()
                .and_then(|l| l.strip_prefix(WARM_PREFIX))
                .map(warm_label)
        })
        .unwrap_or_default()
}

/// The point folder's name of a warm-start file (empty for `none`, the default guess).
fn warm_label(path: &str) -> String {
    let p = Path::new(path.trim());
    match p.parent().and_then(|d| d.file_name()) {
        Some(name) => name.to_string_lossy().to_string(),
        None => String::new(),
    }
}

const WARM_PREFIX: &str = "# warm start: ";

/// Whether the point was solved (Solve_Succeeded) from the same scenario.toml.
fn already_solved(p: &Point) -> Option<SolutionFile> {
    let old = std::fs::read_to_string(p.dir.join("scenario.toml")).ok()?;
    if old != p.text {
        return None;
    }
    let f = SolutionFile::read(&p.dir.join("solution.json")).ok()?;
    (f.status == Status::Succeeded.name() && !f.starts.interrupted).then_some(f)
}

/// The row of a point from its folder, when its scenario.toml is the current one.
fn row_on_disk(p: &Point) -> Row {
    let same = std::fs::read_to_string(p.dir.join("scenario.toml")).is_ok_and(|t| t == p.text);
    match SolutionFile::read(&p.dir.join("solution.json")) {
        Ok(f) if same => Row {
            warm: warm_on_disk(&p.dir),
            ..Row::from_file(&f, None)
        },
        _ => Row::pending(),
    }
}

fn opt<T: ToString>(v: &Option<T>) -> String {
    v.as_ref().map(|x| x.to_string()).unwrap_or_default()
}

/// The grid as `DIR/sweep.json` records it, for `--merge`: the axes' names and every
/// point's index, folder name and values.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
struct Grid {
    axes: Vec<String>,
    points: Vec<GridPoint>,
}

/// One point of a [`Grid`].
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
struct GridPoint {
    index: usize,
    dir: String,
    values: Vec<String>,
}

fn grid_of(axes: &[Axis], points: &[Point]) -> Grid {
    Grid {
        axes: axes.iter().map(|a| a.name.clone()).collect(),
        points: points
            .iter()
            .map(|p| GridPoint {
                index: p.index,
                dir: p
                    .dir
                    .file_name()
                    .map(|n| n.to_string_lossy().to_string())
                    .unwrap_or_default(),
                values: axes
                    .iter()
                    .zip(&p.at)
                    .map(|(a, &j)| value_text(&a.values[j]))
                    .collect(),
            })
            .collect(),
    }
}

/// A CSV field, quoted (RFC 4180) when it holds a comma, a quote or a line break.
pub(super) fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Writes the summary of `rows` (one per grid point) to `path` atomically.
fn write_summary(path: &Path, grid: &Grid, rows: &[Row]) -> Result<(), String> {
    let mut out = String::from("index,label");
    for a in &grid.axes {
        let _ = write!(out, ",{}", csv_field(a));
    }
    out.push_str(",status,exit_code,objective,iterations,solve_seconds,warm_start,resolved");
    for c in CRITERION_NAMES {
        let _ = write!(out, ",{c}");
    }
    out.push('\n');
    for (p, r) in grid.points.iter().zip(rows) {
        let _ = write!(out, "{},{}", p.index, csv_field(&p.dir));
        for v in &p.values {
            let _ = write!(out, ",{}", csv_field(v));
        }
        let _ = write!(
            out,
            ",{},{},{},{},{},{},{}",
            r.status,
            opt(&r.code),
            opt(&r.objective),
            opt(&r.iterations),
            opt(&r.seconds),
            r.warm,
            csv_field(&r.resolved)
        );
        for c in CRITERION_NAMES {
            let _ = write!(out, ",{}", opt(&r.criteria.get(c)));
        }
        out.push('\n');
    }
    write_atomically(path, out.as_bytes()).map_err(|e| e.to_string())
}

/// The summary file of a run: `summary.csv`, or for shard I of N (N > 1)
/// `summary.shard-I-of-N.csv`, so that shards on a shared file system never rewrite
/// one another's rows (`summary.csv` is then rebuilt by [`merge_summary`]).
fn summary_path(out: &Path, shard: (usize, usize)) -> PathBuf {
    if shard.1 > 1 {
        out.join(format!("summary.shard-{}-of-{}.csv", shard.0, shard.1))
    } else {
        out.join("summary.csv")
    }
}

/// Rebuilds `DIR/summary.csv` from `DIR/sweep.json` and the point folders (each point's
/// solution.json and solve.log), under an exclusive lock on `DIR/.summary.lock` so that
/// shards finishing at once write it one after the other; returns (points, solved).
fn merge_summary(out: &Path) -> Result<(usize, usize), String> {
    let grid_path = out.join("sweep.json");
    let text = dmocc::scenario::input::read_text(&grid_path, dmocc::scenario::input::DATA_LIMIT)
        .map_err(|e| {
            format!(
                "{}: cannot read: {e} (fix: give the folder of a sweep: its --out)",
                grid_path.display()
            )
        })?;
    let grid: Grid =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", grid_path.display()))?;
    let lock_path = out.join(".summary.lock");
    let lock = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&lock_path)
        .map_err(|e| format!("{}: {e}", lock_path.display()))?;
    lock.lock()
        .map_err(|e| format!("{}: {e}", lock_path.display()))?;
    let rows: Vec<Row> = grid
        .points
        .iter()
        .map(|p| {
            let dir = out.join("points").join(&p.dir);
            match SolutionFile::read(&dir.join("solution.json")) {
                Ok(f) => Row {
                    warm: warm_on_disk(&dir),
                    ..Row::from_file(&f, None)
                },
                Err(_) => Row::pending(),
            }
        })
        .collect();
    write_summary(&out.join("summary.csv"), &grid, &rows)?;
    Ok((rows.len(), rows.iter().filter(|r| r.succeeded()).count()))
}

/// The progress bar on stderr (only on a terminal and without --quiet).
struct Bar {
    live: bool,
    start: Instant,
}

impl Bar {
    fn draw(&self, done: usize, total: usize, failed: usize, running: usize) {
        if !self.live {
            return;
        }
        let width = 30;
        let filled = (done * width).checked_div(total).unwrap_or(width);
        say_err_part!(
            "\r[{}{}] {done}/{total} points  {failed} failed  {running} running  {:.1} s\x1b[K",
            "#".repeat(filled),
            "-".repeat(width - filled),
            self.start.elapsed().as_secs_f64()
        );
        let _ = std::io::stderr().flush();
    }

    fn clear(&self) {
        if self.live {
            say_err_part!("\r\x1b[K");
            let _ = std::io::stderr().flush();
        }
    }
}

/// A running worker.
struct Job {
    slot: usize,
    warm: String,
    /// Its stdin is a pipe whose end tells it that the sweep is gone.
    child: Child,
    forwarded: bool,
}

/// Locks the point for this sweep: an exclusive lock (flock) on its solve.log, which the
/// worker inherits as its stdout and stderr, so that the lock lasts while the worker
/// runs even if the sweep dies. [`PointLock::Busy`]: another process holds it (the point
/// is being solved); [`PointLock::Solved`]: another process solved it since this sweep
/// started (the lock is released at once). Otherwise clears the point's old results and
/// writes its scenario.toml.
fn lock_point(p: &Point, warm: Option<&Path>) -> Result<PointLock, String> {
    std::fs::create_dir_all(&p.dir).map_err(|e| format!("{}: {e}", p.dir.display()))?;
    let log_path = p.dir.join("solve.log");
    let mut log = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&log_path)
        .map_err(|e| format!("{}: {e}", log_path.display()))?;
    match log.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => return Ok(PointLock::Busy),
        Err(std::fs::TryLockError::Error(e)) => {
            return Err(format!("{}: cannot lock: {e}", log_path.display()))
        }
    }
    if let Some(f) = already_solved(p) {
        return Ok(PointLock::Solved(Box::new(f)));
    }
    log.set_len(0)
        .map_err(|e| format!("{}: {e}", log_path.display()))?;
    let current = std::fs::read_to_string(p.dir.join("scenario.toml"));
    if current.as_deref().ok() != Some(p.text.as_str()) {
        write_atomically(&p.dir.join("scenario.toml"), p.text.as_bytes())
            .map_err(|e| e.to_string())?;
    }
    for old in ["solution.json", "trajectory.csv"] {
        let _ = std::fs::remove_file(p.dir.join(old));
    }
    let _ = writeln!(
        log,
        "{WARM_PREFIX}{}",
        warm.map_or("none".to_string(), |w| w.display().to_string())
    );
    Ok(PointLock::Free(log))
}

/// What [`lock_point`] found.
enum PointLock {
    /// Another process is solving the point.
    Busy,
    /// Another process has solved it (its solution).
    Solved(Box<SolutionFile>),
    /// Locked for this sweep: the point's solve.log.
    Free(std::fs::File),
}

/// Starts `dmocc solve` on a locked point (`log`: its locked solve.log).
fn spawn(p: &Point, warm: Option<&Path>, log: std::fs::File) -> Result<Child, String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot find dmocc itself: {e}"))?;
    let log2 = log.try_clone().map_err(|e| e.to_string())?;
    let mut cmd = Command::new(exe);
    cmd.arg("solve")
        .arg(p.dir.join("scenario.toml"))
        .arg("--out")
        .arg(&p.dir)
        .arg("--quiet")
        .arg("--exit-with-parent")
        // The sweep's --jobs already fills the cores: each point's starts in its worker.
        .arg("--jobs")
        .arg("1");
    if let Some(w) = warm {
        cmd.arg("--warm-start").arg(w);
    }
    // Its own process group: a Ctrl-C on the terminal reaches the sweep only, which
    // forwards it once (a second one would make the worker quit without writing).
    // When the sweep dies, the worker sees the end of its stdin pipe and stops.
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt as _;
        cmd.process_group(0);
    }
    cmd.stdin(Stdio::piped())
        .stdout(Stdio::from(log))
        .stderr(Stdio::from(log2))
        .spawn()
        .map_err(|e| format!("cannot start a worker: {e}"))
}

/// The nearest solved point (normalised parameter space) to `p`.
fn nearest<'a>(axes: &[Axis], p: &Point, solved: &'a [(Vec<usize>, PathBuf)]) -> Option<&'a Path> {
    solved
        .iter()
        .map(|(at, file)| {
            let d: f64 = axes
                .iter()
                .enumerate()
                .map(|(k, a)| (a.coords[at[k]] - a.coords[p.at[k]]).powi(2))
                .sum();
            (d, file)
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, f)| f.as_path())
}

/// Runs `dmocc sweep`.
pub fn run(a: SweepArgs) -> u8 {
    match sweep(a) {
        Ok(code) => code,
        Err((code, msg)) => {
            say_err!("error: {msg}");
            code
        }
    }
}

fn sweep(a: SweepArgs) -> Result<u8, (u8, String)> {
    if let Some(dir) = &a.merge {
        let (total, solved) = merge_summary(dir).map_err(|m| (exit::INPUT, m))?;
        say!(
            "merged {total} points ({solved} solved) into {}",
            dir.join("summary.csv").display()
        );
        return Ok(exit::SUCCESS);
    }
    let scenario = a.scenario.clone().unwrap_or_default();
    let input = |m: String| (exit::INPUT, m);
    let (shard_i, shard_n) = match &a.shard {
        Some(s) => parse_shard(s).map_err(|m| (exit::USAGE, m))?,
        None => (1, 1),
    };
    // A value not of the form PATH=VALUES (no `=`, no path, no values) or a malformed
    // list of values is a bad command line (2); a path that cannot exist is bad input
    // (1), like one the scenario lacks.
    let paths: Vec<&str> = a
        .vary
        .iter()
        .map(|v| split_vary(v).map(|(path, _)| path))
        .collect::<Result<_, _>>()
        .map_err(|m| (exit::USAGE, m))?;
    for path in paths {
        overrides::parse_path(path)
            .map_err(|e| input(format!("{}: --vary {e}", scenario.display())))?;
    }
    let axes: Vec<Axis> = a
        .vary
        .iter()
        .map(|v| parse_axis(v))
        .collect::<Result<_, _>>()
        .map_err(|m| (exit::USAGE, m))?;
    let shown = scenario.display().to_string();
    let text = dmocc::scenario::input::read_text(&scenario, dmocc::scenario::input::SCENARIO_LIMIT)
        .map_err(|e| input(format!("{shown}: cannot read: {e}")))?;
    let base = base_text(&text, &scenario, a.criterion.as_deref()).map_err(input)?;
    let base_scenario = dmocc::scenario::parse(&base, &shown).map_err(|e| input(e.to_string()))?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| super::default_out(&base_scenario.name).join("sweep"));

    // The grid, every point checked before anything is solved.
    let total = grid_size(&axes).map_err(|m| (exit::USAGE, m))?;
    let width = (total.saturating_sub(1)).to_string().len().max(3);
    let mut points = Vec::with_capacity(total);
    for index in 0..total {
        let mut rest = index;
        let mut at = vec![0; axes.len()];
        for (k, x) in axes.iter().enumerate().rev() {
            at[k] = rest % x.values.len();
            rest /= x.values.len();
        }
        let os: Vec<Override> = axes
            .iter()
            .zip(&at)
            .map(|(x, &j)| Override::new(&x.name, x.values[j].clone()))
            .collect();
        let (ptext, _) = overrides::apply(&base, &shown, &os).map_err(|e| input(e.to_string()))?;
        let lbl = label(&axes, &at);
        let values: Vec<String> = axes
            .iter()
            .zip(&at)
            .map(|(x, &j)| format!("{} = {}", x.name, value_text(&x.values[j])))
            .collect();
        let ptext = format!("# dmocc sweep point: {}\n{ptext}", values.join(", "));
        dmocc::scenario::parse(&ptext, &format!("{shown} at point {index} ({lbl})"))
            .map_err(|e| input(e.to_string()))?;
        points.push(Point {
            index,
            dir: out.join("points").join(format!("{index:0width$}_{lbl}")),
            at,
            text: ptext,
        });
    }
    let mine: Vec<usize> = (0..total).filter(|i| i % shard_n == shard_i - 1).collect();

    // What earlier runs solved.
    let mut rows: Vec<Row> = points.iter().map(row_on_disk).collect();
    let mut solved: Vec<(Vec<usize>, PathBuf)> = points
        .iter()
        .zip(&rows)
        .filter(|(_, r)| r.succeeded())
        .map(|(p, _)| (p.at.clone(), p.dir.join("solution.json")))
        .collect();
    let mut queue: std::collections::VecDeque<usize> = Default::default();
    let mut skipped = 0;
    let mut codes: Vec<u8> = Vec::new();
    for &i in &mine {
        let p = &points[i];
        if let Some(f) = already_solved(p) {
            rows[i] = Row {
                warm: warm_on_disk(&p.dir),
                ..Row::from_file(&f, Some(exit::SUCCESS))
            };
            skipped += 1;
            codes.push(exit::SUCCESS);
        } else {
            queue.push_back(i);
        }
    }
    std::fs::create_dir_all(out.join("points")).map_err(|e| {
        (
            exit::OTHER,
            format!("{}: cannot create: {e}", out.display()),
        )
    })?;
    let shard_text = if shard_n > 1 {
        format!(" (shard {shard_i}/{shard_n}: {} points)", mine.len())
    } else {
        String::new()
    };
    say!(
        "sweep {}: {total} points{shard_text} varying {}; skipped {skipped} already solved; {} to solve",
        base_scenario.name,
        axes.iter().map(|x| x.name.as_str()).collect::<Vec<_>>().join(", "),
        queue.len()
    );
    let grid = grid_of(&axes, &points);
    let summary = summary_path(&out, (shard_i, shard_n));
    let grid_text = serde_json::to_string(&grid).map_err(|e| (exit::OTHER, e.to_string()))?;
    write_atomically(&out.join("sweep.json"), grid_text.as_bytes())
        .map_err(|e| (exit::OTHER, e.to_string()))?;
    write_summary(&summary, &grid, &rows).map_err(|m| (exit::OTHER, m))?;

    let jobs = if a.jobs == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        a.jobs
    };
    install_interrupt_handler();
    let bar = Bar {
        live: !a.quiet && std::io::stderr().is_terminal(),
        start: Instant::now(),
    };
    let mut running: Vec<Job> = Vec::new();
    let (mut done, mut failed, mut busy) = (skipped, 0usize, 0usize);
    let to_do = mine.len();
    while !queue.is_empty() || !running.is_empty() {
        while running.len() < jobs && !interrupted() {
            let Some(i) = queue.pop_front() else { break };
            let p = &points[i];
            let warm = nearest(&axes, p, &solved).map(Path::to_path_buf);
            let started = match lock_point(p, warm.as_deref()) {
                Ok(PointLock::Free(log)) => spawn(p, warm.as_deref(), log).map(Some),
                Ok(PointLock::Busy) => Ok(None),
                Ok(PointLock::Solved(f)) => {
                    // Solved by another sweep since this one started: taken as it is.
                    rows[i] = Row {
                        warm: warm_on_disk(&p.dir),
                        ..Row::from_file(&f, Some(exit::SUCCESS))
                    };
                    solved.push((p.at.clone(), p.dir.join("solution.json")));
                    codes.push(exit::SUCCESS);
                    skipped += 1;
                    done += 1;
                    continue;
                }
                Err(m) => Err(m),
            };
            match started {
                Ok(None) => {
                    bar.clear();
                    say!(
                        "  point {:>width$} {:<40} busy: another process is solving it; skipped",
                        p.index,
                        p.dir.file_name().unwrap_or_default().to_string_lossy()
                    );
                    rows[i].status = "busy".into();
                    codes.push(exit::INTERRUPTED);
                    busy += 1;
                    done += 1;
                }
                Ok(Some(child)) => {
                    rows[i].status = "running".into();
                    running.push(Job {
                        slot: i,
                        warm: warm
                            .as_deref()
                            .map(|w| warm_label(&w.display().to_string()))
                            .unwrap_or_default(),
                        child,
                        forwarded: false,
                    })
                }
                Err(m) => {
                    bar.clear();
                    say_err!("error: point {}: {m}", p.index);
                    rows[i] = Row {
                        status: "failed_to_start".into(),
                        code: Some(exit::OTHER),
                        ..Row::default()
                    };
                    codes.push(exit::OTHER);
                    done += 1;
                    failed += 1;
                }
            }
        }
        if interrupted() {
            queue.clear();
            for job in running.iter_mut().filter(|j| !j.forwarded) {
                job.forwarded = true;
                let _ = Command::new("kill")
                    .args(["-INT", &job.child.id().to_string()])
                    .status();
            }
        }
        bar.draw(done, to_do, failed, running.len());
        std::thread::sleep(Duration::from_millis(50));
        let mut k = 0;
        while k < running.len() {
            let status = match running[k].child.try_wait() {
                Ok(Some(s)) => s,
                Ok(None) => {
                    k += 1;
                    continue;
                }
                Err(_) => {
                    let _ = running[k].child.wait();
                    continue;
                }
            };
            let job = running.swap_remove(k);
            let p = &points[job.slot];
            let code = status
                .code()
                .and_then(|c| u8::try_from(c).ok())
                .unwrap_or(exit::OTHER);
            let row = match SolutionFile::read(&p.dir.join("solution.json")) {
                Ok(f) => Row::from_file(&f, Some(code)),
                Err(_) => Row {
                    status: "no_solution".into(),
                    code: Some(code),
                    ..Row::default()
                },
            };
            let row = Row {
                warm: job.warm.clone(),
                ..row
            };
            done += 1;
            if code != exit::SUCCESS {
                failed += 1;
            }
            if row.succeeded() {
                solved.push((p.at.clone(), p.dir.join("solution.json")));
            }
            bar.clear();
            say!(
                "  point {:>width$} {:<40} {:<28} exit {code}  objective {}  iterations {}  {:.2} s  resolved {}",
                p.index,
                p.dir.file_name().unwrap_or_default().to_string_lossy(),
                row.status,
                row.objective.map_or("-".into(), |o| format!("{o:.8e}")),
                opt(&row.iterations),
                row.seconds.unwrap_or(0.0),
                if row.resolved.is_empty() { "-" } else { row.resolved.as_str() }
            );
            if code != exit::SUCCESS && row.status == "no_solution" {
                say_err!(
                    "  point {}: see {}",
                    p.index,
                    p.dir.join("solve.log").display()
                );
            }
            codes.push(code);
            rows[job.slot] = row;
            if let Err(m) = write_summary(&summary, &grid, &rows) {
                say_err!("error: {m}");
            }
        }
    }
    bar.clear();
    // Other shards may have finished points meanwhile.
    for (i, p) in points.iter().enumerate() {
        if i % shard_n != shard_i - 1 {
            rows[i] = row_on_disk(p);
        }
    }
    write_summary(&summary, &grid, &rows).map_err(|m| (exit::OTHER, m))?;
    // summary.csv is rebuilt from the point folders under the summary lock, by shards and
    // by unsharded sweeps alike: two sweeps run at once into one folder (each solving the
    // points the other has not locked) leave one summary with the rows of both.
    merge_summary(&out).map_err(|m| (exit::OTHER, m))?;
    let mut code = codes.iter().copied().max().unwrap_or(exit::SUCCESS);
    let not_run = to_do - done;
    if not_run > 0 {
        code = code.max(exit::INTERRUPTED);
    }
    say!(
        "sweep: {done}/{to_do} points done ({skipped} skipped, {failed} failed{}{}) in {:.1} s; wrote {}",
        if busy > 0 {
            format!(", {busy} busy in another process")
        } else {
            String::new()
        },
        if not_run > 0 {
            format!(", {not_run} not started: interrupted")
        } else {
            String::new()
        },
        bar.start.elapsed().as_secs_f64(),
        summary.display()
    );
    Ok(code)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes() {
        let a = parse_axis("target.z=0.02:0.06:5").unwrap();
        let v: Vec<String> = a.values.iter().map(value_text).collect();
        assert_eq!(v, ["0.02", "0.03", "0.04", "0.05", "0.06"]);
        for (c, x) in a.coords.iter().zip([0.0, 0.25, 0.5, 0.75, 1.0]) {
            assert!((c - x).abs() < 1e-12, "{c} {x}");
        }
        let n = parse_axis("N=10:30:3").unwrap();
        assert_eq!(n.values, [10, 20, 30].map(Value::Integer));
        let t = parse_axis("T=0.5,1.0").unwrap();
        assert_eq!(t.values, [0.5, 1.0].map(Value::Float));
        assert!(parse_axis("T").is_err());
        assert!(parse_axis("T=1:2").is_err());
        assert!(parse_axis("T=1:2:0").is_err());
        assert_eq!(parse_shard("2/3").unwrap(), (2, 3));
        assert!(parse_shard("0/3").is_err() && parse_shard("4/3").is_err());
        assert_eq!(label(&[a, t], &[1, 0]), "target.z=0.03_T=0.5");
        let p = parse_axis("joints[1].bounds_deg[1]=90,100").unwrap();
        assert_eq!(label(&[p], &[1]), "joints.1.bounds_deg.1=100");
        assert_eq!(
            status_by_name("User_Requested_Stop"),
            Some(Status::UserRequestedStop)
        );
    }
}
