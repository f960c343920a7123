//! `--jobs K`: the starts of multi-starts solved by up to K worker processes at once.
//!
//! Ipopt with MUMPS is not thread-safe, so each start runs in a `dmocc solve-start`
//! child process ([`super::jobs_worker`]), started the way `dmocc sweep` starts its
//! workers: in its own process group (a Ctrl-C on the terminal reaches this process only,
//! which forwards it once), with a stdin pipe whose end stops it when this process dies
//! (even by SIGKILL). The results are added to each multi-start in start order
//! ([`MultiStart`]), whatever order they finish in, so the outcome is the serial one;
//! a multi-start that stops early has its still-running starts killed.
use super::exit;
use super::jobs_worker::{WorkerResult, RESULT_PREFIX};
use super::progress::interrupted;
use dmocc::ocp::multistart::{EarlyStop, MultiStart, StoppedEarly};
use dmocc::ocp::problem::OptimalControlProblem;
use dmocc::ocp::solve::OcpSolution;
use std::collections::{BTreeMap, VecDeque};
use std::ffi::OsString;
use std::io::{IsTerminal, Read, Write as _};
use std::process::{Child, Command, Stdio};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// `--jobs`, `--early-stop` and `--no-early-stop` of `dmocc solve` and `dmocc compare`.
#[derive(clap::Args, Debug, Clone)]
pub struct JobsArgs {
    /// Worker processes solving starts at once (default: the number of cores; 1: every
    /// start in this process, one after the other). The result is the same whatever K.
    /// Muscle-driven scenarios always solve in this process.
    #[arg(long, value_name = "K", value_parser = jobs_arg)]
    jobs: Option<usize>,
    /// Stop a multi-start once K starts (the best among them) agree on the best objective
    /// to 1e-8 relative, each with a resolved quality section; the summary and
    /// solution.json (starts.stopped_early) say so.
    #[arg(long, value_name = "K", default_value_t = 3, value_parser = agree_arg)]
    early_stop: usize,
    /// Try every start (no early stop).
    #[arg(long, conflicts_with = "early_stop")]
    no_early_stop: bool,
}

/// `--jobs K`: 1 <= K <= 256.
fn jobs_arg(s: &str) -> Result<usize, String> {
    super::bounded_arg(s, 1, 256, "jobs")
}

/// `--early-stop K`: 1 <= K <= 10000.
fn agree_arg(s: &str) -> Result<usize, String> {
    super::bounded_arg(s, 1, 10_000, "agreeing starts")
}

impl JobsArgs {
    /// The number of worker processes (default: the number of cores).
    pub fn jobs(&self) -> usize {
        self.jobs.unwrap_or_else(|| {
            std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
        })
    }

    /// The early-stop rule (None with `--no-early-stop`).
    pub fn early_stop(&self) -> Option<EarlyStop> {
        (!self.no_early_stop).then_some(EarlyStop {
            agree: self.early_stop,
            ..EarlyStop::default()
        })
    }
}

/// A multi-start's outcome: the best start and the early stop, or the exit code and
/// message of a solve that could not run.
pub type Outcome = Result<(OcpSolution, Option<StoppedEarly>), (u8, String)>;

/// The arguments of `dmocc solve-start` that reproduce a scenario as loaded by the
/// parent: the file, criterion, warm start and the overrides (without `--start`).
pub fn worker_args(
    scenario: &std::path::Path,
    criterion: Option<&str>,
    warm_start: Option<&std::path::Path>,
    o: &super::Overrides,
) -> Vec<OsString> {
    let mut v: Vec<OsString> = vec![scenario.into()];
    let mut pair = |k: &str, x: OsString| {
        v.push(k.into());
        v.push(x);
    };
    if let Some(c) = criterion {
        pair("--criterion", c.into());
    }
    if let Some(w) = warm_start {
        pair("--warm-start", w.into());
    }
    if let Some(n) = o.intervals {
        pair("--intervals", n.to_string().into());
    }
    if let Some(k) = o.starts {
        pair("--starts", k.to_string().into());
    }
    if let Some(ls) = &o.linear_solver {
        pair("--linear-solver", ls.into());
    }
    v
}

/// One multi-start to solve by workers.
pub struct Group<'a> {
    /// Its name in messages (the criterion).
    pub label: String,
    /// The problem (the workers' trajectories are rebuilt on it).
    pub problem: &'a OptimalControlProblem,
    /// Starts planned.
    pub starts: usize,
    /// The worker's arguments ([`worker_args`]).
    pub args: Vec<OsString>,
    /// The error that keeps the problem from being solved (reported in its turn, no
    /// start is run).
    pub invalid: Option<(u8, String)>,
}

/// What one start's worker gave.
enum StartOutcome {
    Solved(Box<OcpSolution>),
    Failed(u8, String),
    /// No result (the process died, or could not start): a failed start.
    Died(String),
}

/// A running worker.
struct Worker {
    group: usize,
    start: usize,
    child: Child,
    out: JoinHandle<Vec<u8>>,
    err: JoinHandle<Vec<u8>>,
    forwarded: bool,
}

/// Where a multi-start stands.
struct State {
    multi: MultiStart,
    /// Results not yet added (their predecessors are still running).
    waiting: BTreeMap<usize, StartOutcome>,
    launched: usize,
    /// Set when the multi-start needs no more starts.
    closed: bool,
    error: Option<(u8, String)>,
    reported: bool,
}

/// Solves `groups` with up to `jobs` workers (the groups' starts in order) and calls
/// `report(g, outcome)` for each group in order as soon as it and those before it are
/// complete. After an interrupt, no new start is launched, the running ones stop at their
/// next iteration, and the groups with at least one start are reported as interrupted
/// (the others are not reported, as a serial run would not have reached them).
pub fn run_groups(
    groups: &[Group],
    jobs: usize,
    early: Option<EarlyStop>,
    quiet: bool,
    report: &mut dyn FnMut(usize, Outcome),
) {
    let mut queue: VecDeque<(usize, usize)> = groups
        .iter()
        .enumerate()
        .filter(|(_, gr)| gr.invalid.is_none())
        .flat_map(|(g, gr)| (0..gr.starts).map(move |k| (g, k)))
        .collect();
    let mut states: Vec<State> = groups
        .iter()
        .map(|gr| State {
            multi: MultiStart::new(gr.starts, early),
            waiting: BTreeMap::new(),
            launched: 0,
            closed: gr.invalid.is_some(),
            error: gr.invalid.clone(),
            reported: false,
        })
        .collect();
    let mut running: Vec<Worker> = Vec::new();
    // Each worker's stdout reader says when its stream ends (the worker is done), so
    // that the next start is launched at once rather than at the next poll.
    let (done_tx, done_rx) = std::sync::mpsc::channel::<()>();
    let live = Live::new(quiet, queue.len());
    let mut next = 0;
    while next < groups.len() {
        while running.len() < jobs.max(1) && !interrupted() {
            let Some((g, k)) = queue.pop_front() else {
                break;
            };
            if states[g].closed {
                continue;
            }
            states[g].launched += 1;
            match spawn(&groups[g], g, k, &done_tx) {
                Ok(w) => running.push(w),
                Err(m) => {
                    states[g].waiting.insert(k, StartOutcome::Died(m));
                }
            }
        }
        if interrupted() {
            queue.clear();
            for w in running.iter_mut().filter(|w| !w.forwarded) {
                w.forwarded = true;
                let _ = Command::new("kill")
                    .args(["-INT", &w.child.id().to_string()])
                    .status();
            }
        }
        live.draw(&states, running.len());
        let _ = done_rx.recv_timeout(Duration::from_millis(20));
        collect_finished(&mut running, groups, &mut states);
        for g in 0..groups.len() {
            if advance(&groups[g], &mut states[g]) {
                cancel(&mut running, g);
            }
            if !states[g].closed
                && interrupted()
                && states[g].waiting.is_empty()
                && states[g].multi.tried() == states[g].launched
                && !running.iter().any(|w| w.group == g)
            {
                states[g].closed = true;
                if states[g].launched < groups[g].starts {
                    states[g].multi.mark_interrupted();
                }
            }
        }
        while next < groups.len() && states[next].closed {
            let st = &mut states[next];
            if (st.launched > 0 || st.error.is_some()) && !st.reported {
                st.reported = true;
                live.clear();
                let multi = std::mem::replace(&mut st.multi, MultiStart::new(0, None));
                let outcome = match st.error.take() {
                    Some(e) => Err(e),
                    None => multi.finish().ok_or_else(|| {
                        (
                            exit::OTHER,
                            format!("{}: no start produced a solution", groups[next].label),
                        )
                    }),
                };
                report(next, outcome);
            }
            next += 1;
        }
    }
    live.clear();
    // Every group is closed; what still runs was cancelled.
    cancel_all(&mut running);
}

/// Adds the group's results that are next in start order; closes the group when its
/// last start is in, when a start stops it (interrupted, early stop) or could not run.
/// Returns true when the group was closed with starts still running.
fn advance(group: &Group, st: &mut State) -> bool {
    if st.closed {
        return false;
    }
    while let Some(outcome) = st.waiting.remove(&st.multi.tried()) {
        match outcome {
            StartOutcome::Solved(sol) => {
                if st.multi.push(*sol) {
                    st.closed = true;
                }
            }
            StartOutcome::Failed(code, message) => {
                st.error = Some((code, message));
                st.closed = true;
            }
            StartOutcome::Died(why) => {
                say_err!(
                    "warning: {}: start {} failed: {why}",
                    group.label,
                    st.multi.tried() + 1
                );
                st.multi.push_failed();
            }
        }
        if st.closed {
            return true;
        }
    }
    if st.multi.tried() == group.starts {
        st.closed = true;
    }
    false
}

/// Reaps the workers that have exited and files their results.
fn collect_finished(running: &mut Vec<Worker>, groups: &[Group], states: &mut [State]) {
    let mut k = 0;
    while k < running.len() {
        if !exited(&mut running[k]) {
            k += 1;
            continue;
        }
        let mut w = running.swap_remove(k);
        let status = w.child.wait();
        let out = w.out.join().unwrap_or_default();
        let err = w.err.join().unwrap_or_default();
        let outcome = read_result(&out, groups[w.group].problem).unwrap_or_else(|why| {
            let last = String::from_utf8_lossy(&err)
                .lines()
                .rev()
                .find(|l| !l.trim().is_empty())
                .map(|l| format!(": {}", l.trim()))
                .unwrap_or_default();
            let how = match status {
                Ok(s) => s.to_string(),
                Err(e) => e.to_string(),
            };
            StartOutcome::Died(format!(
                "its worker process gave no result ({how}; {why}){last}"
            ))
        });
        states[w.group].waiting.insert(w.start, outcome);
    }
}

/// Whether worker `w` has exited. One that has closed its stdout (its result is in) is
/// given up to 0.2 s to exit, so that the next start is launched at once; one that
/// stalls on its way out is reaped at a later round.
fn exited(w: &mut Worker) -> bool {
    if !matches!(w.child.try_wait(), Ok(None)) {
        return true;
    }
    if !w.out.is_finished() {
        return false;
    }
    for _ in 0..200 {
        std::thread::sleep(Duration::from_millis(1));
        if !matches!(w.child.try_wait(), Ok(None)) {
            return true;
        }
    }
    false
}

/// The result line of a worker's stdout.
fn read_result(out: &[u8], problem: &OptimalControlProblem) -> Result<StartOutcome, String> {
    let text = String::from_utf8_lossy(out);
    let line = text
        .lines()
        .rev()
        .find_map(|l| l.strip_prefix(RESULT_PREFIX))
        .ok_or("no result line")?;
    match serde_json::from_str::<WorkerResult>(line).map_err(|e| e.to_string())? {
        WorkerResult::Solved(w) => Ok(StartOutcome::Solved(Box::new(w.into_solution(problem)?))),
        WorkerResult::Failed { code, message } => Ok(StartOutcome::Failed(code, message)),
    }
}

/// Kills the running workers of group `g` (their results are not needed).
fn cancel(running: &mut Vec<Worker>, g: usize) {
    let (mut mine, rest): (Vec<Worker>, Vec<Worker>) = std::mem::take(running)
        .into_iter()
        .partition(|w| w.group == g);
    *running = rest;
    cancel_all(&mut mine);
}

fn cancel_all(workers: &mut Vec<Worker>) {
    for mut w in workers.drain(..) {
        let _ = w.child.kill();
        let _ = w.child.wait();
        let _ = w.out.join();
        let _ = w.err.join();
    }
}

/// Starts `dmocc solve-start` for start `k` of group `g`.
fn spawn(
    group: &Group,
    g: usize,
    k: usize,
    done: &std::sync::mpsc::Sender<()>,
) -> Result<Worker, String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot find dmocc itself: {e}"))?;
    let mut cmd = Command::new(exe);
    cmd.arg("solve-start")
        .args(&group.args)
        .arg("--start")
        .arg(k.to_string())
        .arg("--exit-with-parent");
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt as _;
        cmd.process_group(0);
    }
    let mut child = cmd
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start a worker: {e}"))?;
    let drain = |mut r: Box<dyn Read + Send>, done: Option<std::sync::mpsc::Sender<()>>| {
        std::thread::spawn(move || {
            let mut v = Vec::new();
            let _ = r.read_to_end(&mut v);
            if let Some(done) = done {
                let _ = done.send(());
            }
            v
        })
    };
    let out = drain(
        Box::new(child.stdout.take().expect("piped stdout")),
        Some(done.clone()),
    );
    let err = drain(Box::new(child.stderr.take().expect("piped stderr")), None);
    Ok(Worker {
        group: g,
        start: k,
        child,
        out,
        err,
        forwarded: false,
    })
}

/// The live line on stderr (on a terminal, without --quiet).
struct Live {
    on: bool,
    total: usize,
    start: Instant,
}

impl Live {
    fn new(quiet: bool, total: usize) -> Self {
        Live {
            on: !quiet && std::io::stderr().is_terminal(),
            total,
            start: Instant::now(),
        }
    }

    fn draw(&self, states: &[State], running: usize) {
        if self.on {
            let done: usize = states.iter().map(|s| s.multi.tried()).sum();
            say_err_part!(
                "\rstarts: {done} of up to {} done, {running} running  {:.1} s\x1b[K",
                self.total,
                self.start.elapsed().as_secs_f64()
            );
            let _ = std::io::stderr().flush();
        }
    }

    fn clear(&self) {
        if self.on {
            say_err_part!("\r\x1b[K");
            let _ = std::io::stderr().flush();
        }
    }
}

/// Records the early stop in solution.json (`starts.stopped_early`) and rewrites it.
pub fn note_early_stop(
    dir: &std::path::Path,
    file: &mut dmocc::report::SolutionFile,
    stop: Option<&StoppedEarly>,
) -> Result<(), String> {
    let Some(stop) = stop else {
        return Ok(());
    };
    file.starts.stopped_early = Some(stop.reason());
    file.write(&dir.join("solution.json"))
        .map_err(|e| e.to_string())
}
