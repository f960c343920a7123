//! The hidden `dmocc solve-start` subcommand: one start of a multi-start, solved in its
//! own process for `--jobs` (Ipopt with MUMPS is not thread-safe), and the line it writes
//! on stdout for its parent.
//!
//! The worker loads the scenario exactly as its parent did (the same file, criterion and
//! overrides), builds start k's guess ([`start_guess`]) and solves it with the parent's
//! serial code ([`solve_from_with`]). Its result travels as one JSON line after
//! [`RESULT_PREFIX`]; numbers keep every bit (serde_json's float round trip, NaN and
//! infinities as strings), so the parent rebuilds the same solution as a serial run.
use super::output::{load, solve_error, warm_start};
use super::progress::{install_interrupt_handler, interrupted, watch_parent};
use super::{exit, Overrides};
use dmocc::ipopt::{CallbackTime, CallbackTimes, IterationRecord, Status};
use dmocc::ocp::multistart::start_guess;
use dmocc::ocp::numbers;
use dmocc::ocp::problem::OptimalControlProblem;
use dmocc::ocp::solve::{solve_from_with, OcpSolution, ScaleCheck, StartSummary};
use dmocc::ocp::{Iterate, Quality};
use serde::{Deserialize, Serialize};
use std::io::Write as _;
use std::path::PathBuf;
use std::time::Duration;

/// The start of the line that carries a worker's result on its stdout.
pub const RESULT_PREFIX: &str = "dmocc-start-result ";

/// Arguments of `dmocc solve-start` (given by `--jobs`, not by users).
#[derive(clap::Args, Debug)]
pub struct WorkerArgs {
    /// The scenario file (TOML).
    scenario: PathBuf,
    /// The criterion replacing the scenario's.
    #[arg(long)]
    criterion: Option<String>,
    /// The solution file that replaces start 0's guess.
    #[arg(long)]
    warm_start: Option<PathBuf>,
    /// The start to solve (0: the default guess or the warm start).
    #[arg(long)]
    start: usize,
    /// Stop when stdin reaches its end (the parent holds the other end).
    #[arg(long)]
    exit_with_parent: bool,
    #[command(flatten)]
    overrides: Overrides,
}

/// What a worker sends back.
#[derive(Debug, Serialize, Deserialize)]
pub enum WorkerResult {
    /// The start's solution (whatever Ipopt's status).
    Solved(Box<WireSolution>),
    /// The solve could not run: the exit code and message a serial run gives.
    Failed {
        /// Exit code.
        code: u8,
        /// Message, ready to print.
        message: String,
    },
}

/// An [`OcpSolution`] of one start, in a form that reads back bit for bit.
#[derive(Debug, Serialize, Deserialize)]
pub struct WireSolution {
    criterion: String,
    /// Ipopt's code of the status.
    status: i32,
    #[serde(with = "numbers::one")]
    objective: f64,
    iterations: usize,
    #[serde(with = "numbers::one")]
    solve_seconds: f64,
    /// (calls, nanoseconds) of f, grad_f, g, jac_g, h.
    callback_times: [(usize, u64); 5],
    #[serde(with = "numbers::rows")]
    u: Vec<Vec<f64>>,
    #[serde(with = "numbers::rows")]
    tau: Vec<Vec<f64>>,
    history: Vec<WireRecord>,
    error: Option<String>,
    quality: Quality,
    scale_check: ScaleCheck,
    /// The first-order check in physical units.
    #[serde(default)]
    kkt: dmocc::ocp::kkt_check::PhysicalKkt,
    /// Solved in the redundant transcription.
    #[serde(default)]
    redundant: bool,
    /// Solved in the multiplier transcription.
    #[serde(default)]
    multipliers: bool,
}

/// One [`IterationRecord`].
#[derive(Debug, Serialize, Deserialize)]
struct WireRecord {
    iteration: usize,
    /// objective, inf_pr, inf_du, mu, d_norm, regularization, alpha_du, alpha_pr.
    #[serde(with = "numbers::list")]
    values: Vec<f64>,
    ls_trials: usize,
    restoration: bool,
}

fn times_of(t: &CallbackTimes) -> [(usize, u64); 5] {
    [t.f, t.grad_f, t.g, t.jac_g, t.h].map(|c| {
        (
            c.count,
            u64::try_from(c.total.as_nanos()).unwrap_or(u64::MAX),
        )
    })
}

fn times_from(t: &[(usize, u64); 5]) -> CallbackTimes {
    let c = |i: usize| CallbackTime {
        count: t[i].0,
        total: Duration::from_nanos(t[i].1),
    };
    CallbackTimes {
        f: c(0),
        grad_f: c(1),
        g: c(2),
        jac_g: c(3),
        h: c(4),
    }
}

impl WireSolution {
    /// The wire form of one start's solution.
    pub fn of(sol: &OcpSolution) -> Self {
        WireSolution {
            criterion: sol.criterion.clone(),
            status: sol.status.code(),
            objective: sol.objective,
            iterations: sol.iterations,
            solve_seconds: sol.solve_seconds,
            callback_times: times_of(&sol.callback_times),
            u: sol.trajectory.u.clone(),
            tau: sol.trajectory.tau.clone(),
            history: sol
                .history
                .iter()
                .map(|r| WireRecord {
                    iteration: r.iteration,
                    values: vec![
                        r.objective,
                        r.inf_pr,
                        r.inf_du,
                        r.mu,
                        r.d_norm,
                        r.regularization,
                        r.alpha_du,
                        r.alpha_pr,
                    ],
                    ls_trials: r.ls_trials,
                    restoration: r.restoration,
                })
                .collect(),
            error: sol.error.clone(),
            quality: sol.quality.clone(),
            scale_check: sol.scale_check.clone(),
            kkt: sol.kkt.clone(),
            redundant: sol.transcription == dmocc::ocp::solve::TranscriptionKind::Redundant,
            multipliers: sol.transcription == dmocc::ocp::solve::TranscriptionKind::Multipliers,
        }
    }

    /// The solution again, its trajectory rebuilt on `problem` (the worker's problem).
    pub fn into_solution(self, problem: &OptimalControlProblem) -> Result<OcpSolution, String> {
        let status = Status::from_code(self.status)
            .ok_or_else(|| format!("unknown Ipopt status code {}", self.status))?;
        let shape_ok = self.u.len() == problem.intervals + 1
            && self.tau.len() == problem.intervals
            && self
                .u
                .iter()
                .chain(&self.tau)
                .all(|r| r.len() == problem.dofs());
        if !shape_ok {
            return Err("the worker's trajectory does not fit the problem".into());
        }
        let history = self
            .history
            .iter()
            .map(|r| {
                let v = |i: usize| r.values.get(i).copied().unwrap_or(f64::NAN);
                IterationRecord {
                    iteration: r.iteration,
                    objective: v(0),
                    inf_pr: v(1),
                    inf_du: v(2),
                    mu: v(3),
                    d_norm: v(4),
                    regularization: v(5),
                    alpha_du: v(6),
                    alpha_pr: v(7),
                    ls_trials: r.ls_trials,
                    restoration: r.restoration,
                }
            })
            .collect();
        let success = status.is_success();
        Ok(OcpSolution {
            criterion: self.criterion,
            status,
            objective: self.objective,
            iterations: self.iterations,
            solve_seconds: self.solve_seconds,
            callback_times: times_from(&self.callback_times),
            trajectory: Iterate::new(problem, self.u, self.tau),
            history,
            starts: StartSummary {
                tried: 1,
                converged: usize::from(success),
                reached_best: usize::from(success),
                best: 0,
                objectives: vec![self.objective],
                interrupted: status == Status::UserRequestedStop,
            },
            error: self.error,
            quality: self.quality,
            scale_check: self.scale_check,
            kkt: self.kkt,
            transcription: if self.redundant {
                dmocc::ocp::solve::TranscriptionKind::Redundant
            } else if self.multipliers {
                dmocc::ocp::solve::TranscriptionKind::Multipliers
            } else {
                dmocc::ocp::solve::TranscriptionKind::Reduced
            },
        })
    }
}

/// Runs `dmocc solve-start`: writes the result line and exits 0 (1 when the line cannot
/// be written).
pub fn run(a: WorkerArgs) -> u8 {
    install_interrupt_handler();
    if a.exit_with_parent {
        watch_parent();
    }
    let result = solve_start(&a);
    let line = match serde_json::to_string(&result) {
        Ok(l) => l,
        Err(e) => {
            say_err!("error: cannot encode the result: {e}");
            return exit::OTHER;
        }
    };
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{RESULT_PREFIX}{line}").and_then(|_| out.flush()) {
        Ok(()) => exit::SUCCESS,
        Err(_) => exit::INPUT,
    }
}

fn solve_start(a: &WorkerArgs) -> WorkerResult {
    let failed = |code: u8, message: String| WorkerResult::Failed { code, message };
    let s = match load(&a.scenario, a.criterion.as_deref(), &a.overrides) {
        Ok(s) => s,
        Err(e) => return failed(exit::INPUT, e),
    };
    let warm = match &a.warm_start {
        Some(p) => match warm_start(&s, p) {
            Ok(it) => Some(it),
            Err(e) => return failed(exit::INPUT, e),
        },
        None => None,
    };
    let guess = start_guess(&s.problem, warm.as_ref(), &s.options, a.start);
    match solve_from_with(
        &s.problem,
        &guess,
        &s.options.settings,
        s.options.transcription,
        &mut |_| !interrupted(),
    ) {
        Ok(sol) => WorkerResult::Solved(Box::new(WireSolution::of(&sol))),
        Err(e) => {
            let (code, message) = solve_error(&s, &e);
            failed(code, message)
        }
    }
}
