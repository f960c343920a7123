//! `dmocc simulate`: the forward variational integrator from a torque sequence.
use super::exit;
use super::output::{load, write_trajectory_csv};
use super::Overrides;
use dmocc::mechanics::{simulate, NewtonSettings, SimulationError};
use dmocc::ocp::Iterate;
use dmocc::report::solution_file::write_atomically;
use dmocc::report::SolutionFile;
use std::path::{Path, PathBuf};

/// Arguments of `dmocc simulate`.
#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// The scenario file (TOML): system, duration T, u_0 and pi_0. N is the number of
    /// torque rows, dt = T / N (a solution file's own dt must agree).
    scenario: PathBuf,
    /// The torques: a solution.json (its `tau`), or a CSV with one row of joint torques
    /// \[N m\] per interval (a header line, `#` comments and quoted fields are allowed).
    #[arg(long)]
    torques: PathBuf,
    /// Output folder (default out/<scenario name>/simulation).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Rows of numbers, one per node or interval.
type Rows = Vec<Vec<f64>>;

/// Torques read from a file; with a solution file, also its joint angles and time step.
struct Torques {
    tau: Rows,
    reference: Option<(Rows, f64)>,
}

/// Reads torques from a solution file or a CSV file.
fn read_torques(path: &Path, d: usize) -> Result<Torques, String> {
    let is_json = path.extension().is_some_and(|e| e == "json");
    if is_json {
        let f = SolutionFile::read(path).map_err(|e| e.to_string())?;
        if f.joints.len() != d {
            return Err(format!(
                "{}: field `tau`: rows of {} torques, the scenario has {d} joint angles",
                path.display(),
                f.joints.len()
            ));
        }
        return Ok(Torques {
            tau: f.tau,
            reference: Some((f.u, f.dt)),
        });
    }
    let text = dmocc::scenario::input::read_text(path, dmocc::scenario::input::DATA_LIMIT)
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    Ok(Torques {
        tau: parse_csv(&text, d).map_err(|m| format!("{}: {m}", path.display()))?,
        reference: None,
    })
}

/// Rows of `d` finite torques: `#` starts a comment, a field may be quoted, the first
/// row may be a header.
fn parse_csv(text: &str, d: usize) -> Result<Rows, String> {
    let mut rows = Vec::new();
    let mut seen_data_or_header = false;
    for (line_no, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let fields: Vec<&str> = line
            .split(',')
            .map(|v| v.trim().trim_matches('"').trim())
            .collect();
        let parsed: Vec<Result<f64, &str>> = fields
            .iter()
            .map(|v| v.parse::<f64>().map_err(|_| *v))
            .collect();
        let first = !seen_data_or_header;
        seen_data_or_header = true;
        if let Some(bad) = parsed.iter().position(Result::is_err) {
            if first {
                continue; // header
            }
            return Err(format!(
                "line {}, field {}: `{}` is not a number (fix: one row of {d} comma-separated joint torques [N m] per interval)",
                line_no + 1,
                bad + 1,
                fields[bad]
            ));
        }
        let v: Vec<f64> = parsed.into_iter().map(|r| r.unwrap_or(f64::NAN)).collect();
        if v.len() != d {
            return Err(format!(
                "line {}: {} values, the scenario has {d} joint torques per interval (fix: give {d} values per line)",
                line_no + 1,
                v.len()
            ));
        }
        if let Some(bad) = v.iter().position(|x| !x.is_finite()) {
            return Err(format!(
                "line {}, field {}: {} is not a finite torque (fix: give finite numbers)",
                line_no + 1,
                bad + 1,
                v[bad]
            ));
        }
        rows.push(v);
    }
    if rows.is_empty() {
        return Err("no torque rows (fix: one row of joint torques per interval)".into());
    }
    Ok(rows)
}

/// The step at which a simulation failed.
fn failed_step(e: &SimulationError) -> Option<usize> {
    match e {
        SimulationError::NoConvergence { step, .. } | SimulationError::Singular { step } => {
            Some(*step)
        }
        SimulationError::Dimension(_) => None,
    }
}

/// Runs `dmocc simulate`.
pub fn run(a: SimulateArgs) -> u8 {
    let quiet = Overrides {
        intervals: None,
        starts: None,
        quiet: true,
        linear_solver: None,
    };
    let mut s = match load(&a.scenario, None, &quiet) {
        Ok(s) => s,
        Err(e) => {
            say_err!("error: {e}");
            return exit::INPUT;
        }
    };
    let redundant = s.options.transcription == dmocc::ocp::solve::TranscriptionKind::Redundant;
    if redundant && a.torques.extension().is_some_and(|e| e == "json") {
        say_err!(
            "error: {}: [solver] transcription = \"redundant\": its solutions' controls act on the bodies (P B tau on the directors), not as the joint torques that simulate replays; the solution's own replay is its quality section (quality.replay), or solve with transcription = \"reduced\" to replay joint torques",
            a.scenario.display()
        );
        return exit::INPUT;
    }
    let d = s.problem.dofs();
    let Torques { tau, reference } = match read_torques(&a.torques, d) {
        Ok(t) => t,
        Err(e) => {
            say_err!("error: {e}");
            return exit::INPUT;
        }
    };
    // The time grid follows the torques: N = their count, dt from the scenario's T / N.
    s.problem.intervals = tau.len();
    let dt = s.problem.dt();
    if let Some((_, file_dt)) = &reference {
        if (file_dt - dt).abs() > 1e-9 * dt {
            say_err!(
                "error: {}: field `dt`: the solution's time step is {file_dt} s, but the scenario {} gives T / N = {} / {} = {dt} s (fix: simulate with the scenario the solution was solved for, or set its time.duration to {})",
                a.torques.display(),
                s.file,
                s.problem.duration,
                tau.len(),
                file_dt * tau.len() as f64
            );
            return exit::INPUT;
        }
    }
    let pi0 = s
        .problem
        .initial_momentum
        .clone()
        .unwrap_or_else(|| vec![0.0; d]);
    let newton = NewtonSettings::default();
    let run = |steps: &[Vec<f64>]| {
        simulate(
            &s.problem.system,
            dt,
            &s.problem.initial.u,
            &pi0,
            steps,
            &newton,
        )
    };
    // On a failure, the trajectory up to the failing step is written with the status.
    let (traj, steps, failure) = match run(&tau) {
        Ok(t) => (t, tau.len(), None),
        Err(e) => match failed_step(&e).and_then(|k| run(&tau[..k]).ok().map(|t| (t, k))) {
            Some((t, k)) => (t, k, Some(e)),
            None => {
                say_err!("error: {}: {e}", a.torques.display());
                return exit::OTHER;
            }
        },
    };
    if steps == 0 {
        say_err!(
            "error: {}: {}; it failed at the first step, nothing written",
            a.torques.display(),
            failure.map(|e| e.to_string()).unwrap_or_default()
        );
        return exit::OTHER;
    }
    // The same dt over the steps simulated.
    let mut partial = s.clone();
    partial.problem.intervals = steps;
    partial.problem.duration = dt * steps as f64;
    let it = Iterate::new(&partial.problem, traj.u.clone(), tau[..steps].to_vec());
    let dir = a
        .out
        .unwrap_or_else(|| super::default_out(&s.name).join("simulation"));
    if let Err(e) = std::fs::create_dir_all(&dir) {
        say_err!("error: {}: cannot create: {e}", dir.display());
        return exit::OTHER;
    }
    if let Err(e) = write_trajectory_csv(&dir.join("trajectory.csv"), &s, &it) {
        say_err!("error: {e}");
        return exit::OTHER;
    }
    let status = match &failure {
        Some(e) => format!(
            "failed: {e}; trajectory.csv holds t_0 .. t_{steps} of {} steps\n",
            tau.len()
        ),
        None => format!("completed: {} steps of dt = {dt} s\n", tau.len()),
    };
    if let Err(e) = write_atomically(&dir.join("status.txt"), status.as_bytes()) {
        say_err!("error: {e}");
        return exit::OTHER;
    }
    if let Some(e) = failure {
        say_err!(
            "error: {}: {e}; wrote the {steps} steps before it to {}/trajectory.csv (status in status.txt)",
            a.torques.display(),
            dir.display()
        );
        return exit::OTHER;
    }
    say!(
        "simulated {} steps of dt = {dt} s; wrote {}/trajectory.csv",
        it.intervals(),
        dir.display()
    );
    if let Some((u, _)) = reference {
        let dev = u
            .iter()
            .zip(&traj.u)
            .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
            .fold(0.0f64, f64::max);
        say!("max |u_simulated - u_solution| = {dev:.3e} rad");
    }
    exit::SUCCESS
}
