//! The multi-start: its starting guesses, the best-of rule applied start by start, and the
//! early stop when enough starts agree.
//!
//! [`MultiStart`] is the one place where the best start is chosen, so that a multi-start
//! solved in one process ([`solve_multi`]) and one whose starts are solved by separate
//! processes (the command line's `--jobs`) give the same result: the starts are added in
//! their order, whatever order they finished in.
use super::iterate::Iterate;
use super::problem::OptimalControlProblem;
use super::solve::{
    solve_from_with, starting_guesses, OcpSolution, SolveError, SolveOptions, StartSummary,
};
use crate::ipopt::{CallbackTimes, IterationRecord, Status};

/// The early stop of a multi-start: once `agree` starts (the best among them) have
/// converged to objectives J_j with |J_j - J_best| <= `rel_tol` |J_best| and each has a
/// resolved quality section ([`super::Quality::resolved`]), the remaining starts are not
/// tried. J_best is the best objective of the starts tried so far.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EarlyStop {
    /// How many starts must agree (including the best). Default 3.
    pub agree: usize,
    /// Relative agreement of the objectives. Default 1e-8.
    pub rel_tol: f64,
}

impl Default for EarlyStop {
    fn default() -> Self {
        EarlyStop {
            agree: 3,
            rel_tol: 1e-8,
        }
    }
}

/// A multi-start that stopped before its last start by the [`EarlyStop`] rule.
#[derive(Clone, Debug, PartialEq)]
pub struct StoppedEarly {
    /// The rule that stopped it.
    pub rule: EarlyStop,
    /// Starts tried.
    pub tried: usize,
    /// Starts planned (`SolveOptions::starts`).
    pub planned: usize,
    /// The agreeing starts (0: the default guess).
    pub agreeing: Vec<usize>,
}

impl StoppedEarly {
    /// The reason in words, e.g. `3 starts (1, 2, 4) agreed on the best objective to 1e-8
    /// relative, each resolved; 5 of 8 starts not tried`.
    pub fn reason(&self) -> String {
        let list: Vec<String> = self.agreeing.iter().map(|k| (k + 1).to_string()).collect();
        format!(
            "{} starts ({}) agreed on the best objective to {:e} relative, each resolved; {} of {} starts not tried",
            self.agreeing.len(),
            list.join(", "),
            self.rule.rel_tol,
            self.planned - self.tried,
            self.planned
        )
    }
}

/// The running result of a multi-start: the starts' solutions added in start order.
#[derive(Debug)]
pub struct MultiStart {
    early: Option<EarlyStop>,
    planned: usize,
    best: Option<OcpSolution>,
    best_index: usize,
    /// Objective of every start tried (NaN for failures).
    objectives: Vec<f64>,
    /// Whether each start converged with a resolved quality section.
    resolved: Vec<bool>,
    seconds: f64,
    times: CallbackTimes,
    interrupted: bool,
    stopped_early: Option<StoppedEarly>,
}

impl MultiStart {
    /// A multi-start of `planned` starts, with the early stop `early` (None: every start).
    pub fn new(planned: usize, early: Option<EarlyStop>) -> Self {
        MultiStart {
            early,
            planned,
            best: None,
            best_index: 0,
            objectives: Vec::new(),
            resolved: Vec::new(),
            seconds: 0.0,
            times: CallbackTimes::default(),
            interrupted: false,
            stopped_early: None,
        }
    }

    /// Starts added so far.
    pub fn tried(&self) -> usize {
        self.objectives.len()
    }

    /// The early stop, once it happened.
    pub fn stopped_early(&self) -> Option<&StoppedEarly> {
        self.stopped_early.as_ref()
    }

    /// Adds the next start's solution. The best is the first converged start with the
    /// lowest objective (a converged start beats a failed one). Returns true when the
    /// multi-start stops here: the start was interrupted (User_Requested_Stop), or the
    /// early stop holds.
    pub fn push(&mut self, sol: OcpSolution) -> bool {
        let k = self.objectives.len();
        let stopped = sol.status == Status::UserRequestedStop;
        self.seconds += sol.solve_seconds;
        self.times.accumulate(&sol.callback_times);
        let success = sol.status.is_success();
        self.objectives
            .push(if success { sol.objective } else { f64::NAN });
        self.resolved.push(success && sol.quality.resolved);
        let better = match &self.best {
            None => true,
            Some(b) => {
                (success && !b.status.is_success())
                    || (success == b.status.is_success() && sol.objective < b.objective)
            }
        };
        if better {
            self.best = Some(sol);
            self.best_index = k;
        }
        if stopped {
            self.interrupted = true;
            return true;
        }
        self.check_early_stop()
    }

    /// Adds a start that produced no solution (e.g. its worker process died): tried and
    /// failed, as a start whose Ipopt run failed.
    pub fn push_failed(&mut self) {
        self.objectives.push(f64::NAN);
        self.resolved.push(false);
    }

    /// Records that the multi-start was interrupted before every start ran.
    pub fn mark_interrupted(&mut self) {
        self.interrupted = true;
    }

    /// Whether the early stop holds after the starts added so far (and records it).
    fn check_early_stop(&mut self) -> bool {
        let (Some(rule), Some(best)) = (self.early, &self.best) else {
            return false;
        };
        let tried = self.objectives.len();
        if tried >= self.planned || !self.resolved[self.best_index] {
            return false;
        }
        let tol = rule.rel_tol * best.objective.abs().max(1e-300);
        let agreeing: Vec<usize> = (0..tried)
            .filter(|&j| self.resolved[j] && (self.objectives[j] - best.objective).abs() <= tol)
            .collect();
        if agreeing.len() < rule.agree.max(1) {
            return false;
        }
        self.stopped_early = Some(StoppedEarly {
            rule,
            tried,
            planned: self.planned,
            agreeing,
        });
        true
    }

    /// The best start with the summary of all (None when no start produced a solution),
    /// and the early stop if it happened. `solve_seconds` and `callback_times` are the
    /// sums over the starts.
    pub fn finish(self) -> Option<(OcpSolution, Option<StoppedEarly>)> {
        let mut best = self.best?;
        let objectives = self.objectives;
        let converged = objectives.iter().filter(|o| o.is_finite()).count();
        let reached_best = objectives
            .iter()
            .filter(|o| (*o - best.objective).abs() <= 1e-6 * best.objective.abs().max(1e-300))
            .count();
        best.solve_seconds = self.seconds;
        best.callback_times = self.times;
        best.starts = StartSummary {
            tried: objectives.len(),
            converged,
            reached_best,
            best: self.best_index,
            objectives,
            interrupted: self.interrupted,
        };
        Some((best, self.stopped_early))
    }
}

/// The starting trajectory of start `k` (0: `start` if given, else the default guess) of
/// a multi-start with `options.seed`: the same as the k-th of
/// [`starting_guesses`]`(problem, options.starts, options.seed)` for any `starts > k`.
pub fn start_guess(
    problem: &OptimalControlProblem,
    start: Option<&Iterate>,
    options: &SolveOptions,
    k: usize,
) -> Iterate {
    match (k, start) {
        (0, Some(s)) => s.clone(),
        _ => starting_guesses(problem, k + 1, options.seed)
            .pop()
            .expect("k + 1 guesses"),
    }
}

/// Solves with `options.starts` starts in order, keeps the best converged one
/// ([`MultiStart::push`]) and stops early by `early` (None: every start is tried).
pub fn solve_multi(
    problem: &OptimalControlProblem,
    start: Option<&Iterate>,
    options: &SolveOptions,
    early: Option<EarlyStop>,
    progress: &mut dyn FnMut(usize, &IterationRecord) -> bool,
) -> Result<(OcpSolution, Option<StoppedEarly>), SolveError> {
    problem.validate()?;
    let mut guesses = starting_guesses(problem, options.starts.max(1), options.seed);
    if let Some(s) = start {
        guesses[0] = s.clone();
    }
    let mut multi = MultiStart::new(guesses.len(), early);
    for (k, guess) in guesses.iter().enumerate() {
        let sol = solve_from_with(
            problem,
            guess,
            &options.settings,
            options.transcription,
            &mut |r| progress(k, r),
        )?;
        if multi.push(sol) {
            break;
        }
    }
    Ok(multi.finish().expect("at least one start"))
}
