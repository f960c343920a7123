//! `dmocc simulate`: the forward variational integrator from a torque sequence.
use super::exit;
use super::output::{load, write_trajectory_csv};
use super::Overrides;
use dmocc::mechanics::{simulate, NewtonSettings};
use dmocc::ocp::Iterate;
use dmocc::report::SolutionFile;
use std::path::{Path, PathBuf};

/// Arguments of `dmocc simulate`.
#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// The scenario file (TOML): system, time grid, u_0 and pi_0.
    scenario: PathBuf,
    /// The torques: a solution.json (its `tau`), or a CSV with one row of joint torques
    /// \[N m\] per interval (a header line is allowed).
    #[arg(long)]
    torques: PathBuf,
    /// Output folder (default out/<scenario name>/simulation).
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    overrides: Overrides,
}

/// Rows of numbers, one per node or interval.
type Rows = Vec<Vec<f64>>;

/// Reads torques; with a solution file, also its joint angles for comparison.
fn read_torques(path: &Path, d: usize) -> Result<(Rows, Option<Rows>), String> {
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
        return Ok((f.tau, Some(f.u)));
    }
    let text = dmocc::scenario::input::read_text(path, dmocc::scenario::input::DATA_LIMIT)
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let mut rows = Vec::new();
    for (line_no, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let values: Result<Vec<f64>, _> =
            line.split(',').map(|v| v.trim().parse::<f64>()).collect();
        match values {
            Ok(v) if v.len() == d && v.iter().all(|x| x.is_finite()) => rows.push(v),
            Ok(v) => {
                return Err(format!(
                    "{}: line {}: {} values, need {d} finite joint torques per line",
                    path.display(),
                    line_no + 1,
                    v.len()
                ))
            }
            Err(_) if rows.is_empty() && line_no == 0 => continue, // header
            Err(e) => return Err(format!("{}: line {}: {e}", path.display(), line_no + 1)),
        }
    }
    if rows.is_empty() {
        return Err(format!("{}: no torque rows", path.display()));
    }
    Ok((rows, None))
}

/// Runs `dmocc simulate`.
pub fn run(a: SimulateArgs) -> u8 {
    let mut s = match load(&a.scenario, None, &a.overrides) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return exit::INPUT;
        }
    };
    let d = s.problem.dofs();
    let (tau, reference) = match read_torques(&a.torques, d) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: {e}");
            return exit::INPUT;
        }
    };
    // The time grid follows the torques: N = their count, dt from the scenario's T / N.
    s.problem.intervals = tau.len();
    let dt = s.problem.dt();
    let pi0 = s
        .problem
        .initial_momentum
        .clone()
        .unwrap_or_else(|| vec![0.0; d]);
    let traj = match simulate(
        &s.problem.system,
        dt,
        &s.problem.initial.u,
        &pi0,
        &tau,
        &NewtonSettings::default(),
    ) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: {}: {e}", a.torques.display());
            return exit::OTHER;
        }
    };
    let it = Iterate::new(&s.problem, traj.u.clone(), tau);
    let dir = a
        .out
        .unwrap_or_else(|| super::default_out(&s.name).join("simulation"));
    if let Err(e) = std::fs::create_dir_all(&dir) {
        eprintln!("error: {}: cannot create: {e}", dir.display());
        return exit::OTHER;
    }
    if let Err(e) = write_trajectory_csv(&dir.join("trajectory.csv"), &s, &it) {
        eprintln!("error: {e}");
        return exit::OTHER;
    }
    say!(
        "simulated {} steps of dt = {dt} s; wrote {}/trajectory.csv",
        it.intervals(),
        dir.display()
    );
    if let Some(u) = reference {
        let dev = u
            .iter()
            .zip(&traj.u)
            .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
            .fold(0.0f64, f64::max);
        say!("max |u_simulated - u_solution| = {dev:.3e} rad");
    }
    exit::SUCCESS
}
