//! `dmocc solve`.
use super::output::{load, warm_start, write_solution};
use super::progress::{install_interrupt_handler, Progress};
use super::{exit, status_code, Overrides};
use dmocc::ocp::multistart::solve_multi;
use std::path::PathBuf;

/// Arguments of `dmocc solve`.
#[derive(clap::Args, Debug)]
pub struct SolveArgs {
    /// The scenario file (TOML).
    scenario: PathBuf,
    /// Solve this criterion instead of the scenario's (min_effort, min_torque_change,
    /// min_kinetic_energy, min_jerk, min_angular_jerk, min_jerk_interior; on a
    /// muscle-driven scenario also min_excitation, min_activation, min_jerk+10min_excitation,
    /// min_kinetic_energy+1e-4min_excitation, while a torque criterion there solves the
    /// torque-driven skeleton).
    #[arg(long, value_parser = super::compare::compared_criterion_arg)]
    criterion: Option<String>,
    /// Output folder (default out/<scenario name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Start from this solution file (resampled when its N differs).
    #[arg(long)]
    warm_start: Option<PathBuf>,
    /// Also write the starting trajectory (the default guess, or the warm start) as
    /// DIR/guess.json, in the solution file format with status `initial_guess`.
    #[arg(long)]
    write_guess: bool,
    /// Also write the scaled NLP as Ipopt is handed it at the start (factors, bounds,
    /// x_0, f(x_0), g(x_0), options) as DIR/nlp_start.json, for the CasADi peer
    /// (benches/peer; torque- and muscle-driven scenarios, transcription = "reduced").
    #[arg(long)]
    write_nlp: bool,
    /// Also write the solve's time and the time in each NLP callback as
    /// DIR/timings.json (for the CasADi peer's race, benches/peer).
    #[arg(long)]
    write_timings: bool,
    /// Re-solve on grids of 2N, 4N, ... from the interpolated solution until the objective
    /// changes by less than this relative amount and the quality section is clean (at most
    /// N = 1600); writes the finest solution with the sequence of grids.
    #[arg(long, value_name = "REL_TOL", num_args = 0..=1, default_missing_value = "1e-3")]
    refine: Option<f64>,
    /// (For `dmocc sweep`'s workers.) Stop when stdin reaches its end: the sweep that
    /// started this process holds the other end of the pipe.
    #[arg(long, hide = true)]
    exit_with_parent: bool,
    #[command(flatten)]
    overrides: Overrides,
    #[command(flatten)]
    jobs: super::jobs::JobsArgs,
}

/// The first option given that a muscle-driven solve does not honour (`--write-guess`,
/// `--write-nlp` and `--write-timings` it does: see [`super::muscles::solve`]).
fn unsupported_on_muscles(a: &SolveArgs) -> Option<&'static str> {
    [
        (a.warm_start.is_some(), "--warm-start"),
        (a.refine.is_some(), "--refine"),
        (
            a.overrides.starts.is_some_and(|k| k > 1),
            "--starts above 1",
        ),
    ]
    .into_iter()
    .find_map(|(given, flag)| given.then_some(flag))
}

/// Runs `dmocc solve`.
pub fn run(a: SolveArgs) -> u8 {
    let muscle_criterion = a
        .criterion
        .as_deref()
        .filter(|c| super::muscles::is_compared(c));
    let torque_criterion = a
        .criterion
        .as_deref()
        .filter(|_| muscle_criterion.is_none());
    let s = match load(&a.scenario, torque_criterion, &a.overrides) {
        Ok(s) => s,
        Err(e) => {
            say_err!("error: {e}");
            return exit::INPUT;
        }
    };
    match (&s.muscles, muscle_criterion) {
        (Some(p), _) if torque_criterion.is_none() => {
            if let Some(flag) = unsupported_on_muscles(&a) {
                say_err!(
                    "error: {flag} is not supported on a muscle-driven scenario ({}); leave it out",
                    a.scenario.display()
                );
                return exit::USAGE;
            }
            if let Some(e) = a.write_nlp.then(|| super::peer_nlp::refusal(&s)).flatten() {
                say_err!("error: {e}");
                return exit::USAGE;
            }
            let files = super::peer_nlp::PeerFiles {
                guess: a.write_guess,
                nlp: a.write_nlp,
                timings: a.write_timings,
            };
            return super::muscles::solve(
                &s,
                p,
                muscle_criterion,
                a.out.clone(),
                a.overrides.quiet,
                files,
            );
        }
        (None, Some(m)) => {
            say_err!(
                "error: --criterion {m}: a muscle criterion, and {} has no [muscles] table",
                a.scenario.display()
            );
            return exit::USAGE;
        }
        // A torque criterion on a muscle-driven scenario solves its torque-driven skeleton.
        _ => {}
    }
    if let Some(e) = a.write_nlp.then(|| super::peer_nlp::refusal(&s)).flatten() {
        say_err!("error: {e}");
        return exit::USAGE;
    }
    let start = match &a.warm_start {
        Some(p) => match warm_start(&s, p) {
            Ok(it) => Some(it),
            Err(e) => {
                say_err!("error: {e}");
                return exit::INPUT;
            }
        },
        None => None,
    };
    let name = s.problem.criterion.name();
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| super::default_out(&s.name).join(super::paths::component(&name)));
    if a.write_guess {
        let guess = start
            .clone()
            .unwrap_or_else(|| dmocc::ocp::initial_guess::default_guess(&s.problem));
        if let Err((code, e)) = write_guess(&dir, &s, guess) {
            say_err!("error: {e}");
            return code;
        }
    }
    if a.write_nlp {
        let guess = start
            .clone()
            .unwrap_or_else(|| dmocc::ocp::initial_guess::default_guess(&s.problem));
        if let Err((code, e)) = super::peer_nlp::write_nlp(&dir, &s, &guess) {
            say_err!("error: {e}");
            return code;
        }
    }
    install_interrupt_handler();
    if a.exit_with_parent {
        super::progress::watch_parent();
    }
    let (sol, stopped_early) = match solve_starts(&a, &s, start.as_ref(), &name) {
        Ok(r) => r,
        Err((code, message)) => {
            say_err!("error: {message}");
            return code;
        }
    };
    let timings = a
        .write_timings
        .then(|| (dir.clone(), super::peer_nlp::Timings::of(&sol)));
    let (s, sol, levels) = match a.refine {
        None => (s, sol, None),
        Some(rel_tol) => {
            match super::refine::refine_solution(&s, sol, rel_tol, &name, a.overrides.quiet) {
                Ok((fine, sol, levels)) => (fine, sol, Some(levels)),
                Err(code) => return code,
            }
        }
    };
    let dir = a
        .out
        .unwrap_or_else(|| super::default_out(&s.name).join(super::paths::component(&name)));
    let mut file = match write_solution(&dir, &s, &sol) {
        Ok(mut f) => {
            if levels.is_some() {
                f.refinement = levels;
                if let Err(e) = f.write(&dir.join("solution.json")) {
                    say_err!("error: {e}");
                    return exit::OTHER;
                }
            }
            f
        }
        Err(e) => {
            say_err!("error: {e}");
            return exit::OTHER;
        }
    };
    if let Err(e) = super::jobs::note_early_stop(&dir, &mut file, stopped_early.as_ref()) {
        say_err!("error: {e}");
        return exit::OTHER;
    }
    say!(
        "{name}: {}  objective {:.10e}  iterations {}  time {:.3} s  starts {}/{} reached the best",
        sol.status,
        sol.objective,
        sol.iterations,
        sol.solve_seconds,
        sol.starts.reached_best,
        sol.starts.tried
    );
    if let Some(e) = &stopped_early {
        say!("  early stop: {}", e.reason());
    }
    let r = &file.residuals;
    say!(
        "  residuals: DEL {:.1e}, pi_0 {:.1e}, pi_N {:.1e}, target {:.1e} m, bounds {:.1e}, g(q) {:.1e}",
        r.del_max, r.initial_momentum, r.final_momentum, r.target, r.bound_violation, r.holonomic
    );
    if let Some(k) = &file.kkt {
        say!(
            "  first order (physical units, the solution's own scales): stationarity {:.1e}, feasibility {:.1e}: {}",
            k.stationarity,
            k.feasibility,
            if k.passed { "ok" } else { "NOT MET" }
        );
    }
    say!(
        "  {}",
        dmocc::report::quality_summary::quality_line(&sol.quality)
    );
    for w in &sol.quality.warnings {
        say_err!("warning: {name}: {w}");
    }
    say!("  wrote {}/solution.json and trajectory.csv", dir.display());
    let timings_failed =
        timings.and_then(|(dir, t)| super::peer_nlp::write_timings(&dir, &t).err());
    if let Some((_, e)) = &timings_failed {
        say_err!("error: {e}");
    }
    if let Some(e) = &sol.error {
        say_err!(
            "error: {}: evaluation failed: {e}; wrote the last point evaluated",
            s.file
        );
    }
    if sol.starts.interrupted {
        say_err!(
            "interrupted after {} of the starts; wrote the best solution found",
            sol.starts.tried
        );
        return exit::INTERRUPTED;
    }
    match timings_failed {
        Some((code, _)) => code,
        None => status_code(sol.status),
    }
}

/// The multi-start: in this process (`--jobs 1`, or a single start), else by worker
/// processes (see [`super::jobs`]); the same result either way.
fn solve_starts(
    a: &SolveArgs,
    s: &dmocc::scenario::Scenario,
    start: Option<&dmocc::ocp::Iterate>,
    name: &str,
) -> super::jobs::Outcome {
    let jobs = a.jobs.jobs().min(s.options.starts);
    let early = a.jobs.early_stop();
    if jobs <= 1 {
        let mut progress = Progress::new(name, a.overrides.quiet);
        let r = solve_multi(&s.problem, start, &s.options, early, &mut |k, r| {
            progress.update(k, r)
        });
        progress.finish();
        return r.map_err(|e| super::output::solve_error(s, &e));
    }
    s.problem
        .validate()
        .map_err(|e| super::output::solve_error(s, &e.into()))?;
    let group = super::jobs::Group {
        label: name.to_string(),
        problem: &s.problem,
        starts: s.options.starts,
        args: super::jobs::worker_args(
            &a.scenario,
            a.criterion.as_deref(),
            a.warm_start.as_deref(),
            &a.overrides,
        ),
        invalid: None,
    };
    let mut outcome = None;
    super::jobs::run_groups(&[group], jobs, early, a.overrides.quiet, &mut |_, o| {
        outcome = Some(o)
    });
    outcome.unwrap_or_else(|| {
        Err((
            exit::INTERRUPTED,
            format!("{}: interrupted before the first start", s.file),
        ))
    })
}

/// Writes the starting trajectory as DIR/guess.json.
fn write_guess(
    dir: &std::path::Path,
    s: &dmocc::scenario::Scenario,
    guess: dmocc::ocp::Iterate,
) -> Result<(), (u8, String)> {
    let nlp = dmocc::ocp::Transcription::new(s.problem.clone(), &guess)
        .map_err(|e| (exit::INPUT, super::output::problem_error(s, &e.to_string())))?;
    std::fs::create_dir_all(dir).map_err(|e| {
        (
            exit::OTHER,
            format!("{}: cannot create: {e}", dir.display()),
        )
    })?;
    let objective = s.problem.criterion.value(&nlp.context(), &guess);
    let pseudo = guess_solution(
        s,
        &s.problem,
        s.problem.criterion.name(),
        objective,
        guess.clone(),
    );
    let res = dmocc::ocp::checks::residuals(&nlp, &guess);
    let mut file =
        dmocc::report::SolutionFile::new(&s.name, &s.problem, &pseudo, &s.dof_names, res);
    file.status = "initial_guess".into();
    file.write(&dir.join("guess.json"))
        .map_err(|e| (exit::OTHER, e.to_string()))
}

/// The starting trajectory `guess` of `problem` as a solution (no iteration, no time), for
/// the solution file that `--write-guess` writes with status `initial_guess`.
pub(super) fn guess_solution(
    s: &dmocc::scenario::Scenario,
    problem: &dmocc::ocp::OptimalControlProblem,
    criterion: String,
    objective: f64,
    guess: dmocc::ocp::Iterate,
) -> dmocc::ocp::solve::OcpSolution {
    use dmocc::ocp::solve::{OcpSolution, StartSummary};
    let quality = dmocc::ocp::quality::assess(
        problem,
        &guess,
        s.options.transcription.forcing(),
        &Default::default(),
    );
    OcpSolution {
        transcription: Default::default(),
        criterion,
        status: dmocc::ipopt::Status::Succeeded,
        objective,
        iterations: 0,
        solve_seconds: 0.0,
        callback_times: Default::default(),
        trajectory: guess,
        history: Vec::new(),
        starts: StartSummary {
            tried: 0,
            converged: 0,
            reached_best: 0,
            best: 0,
            objectives: Vec::new(),
            interrupted: false,
        },
        error: None,
        scale_check: Default::default(),
        kkt: Default::default(),
        quality,
    }
}
