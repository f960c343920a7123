//! The `dmocc` command line: thin commands over the library.

/// println! that ignores a closed pipe (`dmocc compare ... | head`) instead of panicking.
macro_rules! say {
    () => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout());
    }};
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

/// eprintln! that ignores a closed stderr (`dmocc solve ... 2>&1 | head`): the run goes on
/// and writes its files, only the text is lost.
macro_rules! say_err {
    () => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr());
    }};
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

/// eprint! that ignores a closed stderr (the progress lines).
macro_rules! say_err_part {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stderr(), $($arg)*);
    }};
}

mod check;
mod compare;
mod jobs;
mod jobs_worker;
mod muscles;
mod output;
mod paths;
mod peer_nlp;
mod plot;
mod progress;
mod refine;
mod simulate;
mod solve;
mod sweep;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Exit codes, one per outcome (documented in `dmocc --help`).
pub mod exit {
    /// Ipopt's Solve_Succeeded (every start converged or the best did).
    pub const SUCCESS: u8 = 0;
    /// Bad input: a scenario, solution or torque file that cannot be used.
    pub const INPUT: u8 = 1;
    /// Bad command line (clap's own code).
    pub const USAGE: u8 = 2;
    /// Solved_To_Acceptable_Level: converged to Ipopt's looser acceptable tolerance.
    pub const ACCEPTABLE: u8 = 3;
    /// Infeasible_Problem_Detected.
    pub const INFEASIBLE: u8 = 4;
    /// Maximum_Iterations_Exceeded or Maximum_CpuTime_Exceeded.
    pub const LIMIT: u8 = 5;
    /// Restoration_Failed, Search_Direction_Becomes_Too_Small, Diverging_Iterates or
    /// Error_In_Step_Computation.
    pub const NO_PROGRESS: u8 = 6;
    /// User_Requested_Stop (Ctrl-C).
    pub const INTERRUPTED: u8 = 7;
    /// Invalid_Number_Detected or a callback that failed (evaluation error).
    pub const EVALUATION: u8 = 8;
    /// Any other Ipopt failure, or a simulation that did not converge.
    pub const OTHER: u8 = 9;
    /// Every solve succeeded but the report is incomplete: a figure or criterion was left
    /// out (the report and the output say which and why).
    pub const REPORT_INCOMPLETE: u8 = 10;
}

const EXIT_CODES: &str = "\
Exit status:
  0  Solve_Succeeded
  1  bad input (scenario, solution or torque file; also a problem that cannot be posed,
     e.g. a target component the point can never reach, an [solver.options] entry
     Ipopt refuses, a linear solver whose library is missing, or a --vary that names no
     field of the scenario or gives it a value it cannot take): the message names file,
     line, column, field and fix
  2  bad command line (unknown option, --starts 0, --intervals 1, an unknown --criterion
     or --linear-solver, a --vary that is not PATH=V1,V2,... or PATH=A:B:K, --write-nlp
     with a solver.transcription other than \"reduced\")
  3  Solved_To_Acceptable_Level
  4  Infeasible_Problem_Detected
  5  Maximum_Iterations_Exceeded / Maximum_CpuTime_Exceeded
  6  Restoration_Failed / Search_Direction_Becomes_Too_Small / Diverging_Iterates / Error_In_Step_Computation
  7  User_Requested_Stop (Ctrl-C: the iterate reached is written)
  8  Invalid_Number_Detected or an evaluation error in a callback
  9  any other failure (other Ipopt statuses, a simulation that does not converge,
     an output file that cannot be written)
  10  compare/plot: everything solved but a figure or criterion was left out (listed in
     the report)
  130  a second Ctrl-C (or SIGTERM) while the first is being handled: quit at once,
     without writing
A failed solve still writes its last iterate with its status.";

/// Structure-preserving optimal control of constrained multibody systems (DMOCC).
#[derive(Parser, Debug)]
#[command(name = "dmocc", version, about, after_help = EXIT_CODES)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Solve a scenario; writes DIR/solution.json and DIR/trajectory.csv.
    Solve(solve::SolveArgs),
    /// Solve the four criteria of the paper and compare them (Table 2, cross table).
    Compare(compare::CompareArgs),
    /// Run the forward variational integrator from a torque file (a solution.json works).
    Simulate(simulate::SimulateArgs),
    /// Validate a scenario without solving and print the model summary.
    Check(check::CheckArgs),
    /// Draw the figures (SVG) and tables of any set of solution files.
    Plot(plot::PlotArgs),
    /// Solve a grid of parameter values (--vary PATH=A:B:K or PATH=V1,V2,...), one worker
    /// process per point; writes DIR/points/*/ and DIR/summary.csv.
    ///
    /// Each point warm-starts from the nearest point solved so far. A rerun skips the
    /// points already solved (Solve_Succeeded from the same scenario.toml). Exit status: 0
    /// when every point of the shard succeeded, else the largest exit code of its points
    /// (the codes of `dmocc --help`); 7 when interrupted before every point was solved.
    Sweep(sweep::SweepArgs),
    /// (For `--jobs`.) Solve one start of a multi-start and write the result on stdout.
    #[command(hide = true)]
    SolveStart(jobs_worker::WorkerArgs),
}

/// Common overrides of a scenario.
#[derive(clap::Args, Debug, Clone)]
pub struct Overrides {
    /// Number of time intervals N (overrides time.intervals; 4 to 1000000).
    #[arg(long, value_parser = intervals_arg)]
    intervals: Option<usize>,
    /// Number of starts of the multi-start (overrides solver.starts; 1 to 10000).
    #[arg(long, value_parser = starts_arg)]
    pub(super) starts: Option<usize>,
    /// Do not show progress.
    #[arg(long, short)]
    quiet: bool,
    /// Ipopt's linear solver: mumps (default), dmocc (dmocc's own KKT solver),
    /// or ma27, ma57, ma77, ma86, ma97, pardiso when their library (libhsl.so,
    /// libpardiso.so) is on the loader's path (checked before solving); overrides
    /// the scenario's linear_solver.
    #[arg(long, value_name = "SOLVER",
          value_parser = clap::builder::PossibleValuesParser::new(dmocc::ipopt::LINEAR_SOLVERS))]
    linear_solver: Option<String>,
}

/// `--intervals N`: 4 <= N <= 1000000 (else a bad command line, exit 2).
fn intervals_arg(s: &str) -> Result<usize, String> {
    bounded_arg(s, 4, 1_000_000, "intervals")
}

/// `--starts K`: 1 <= K <= 10000.
fn starts_arg(s: &str) -> Result<usize, String> {
    bounded_arg(s, 1, 10_000, "starts")
}

fn bounded_arg(s: &str, lo: usize, hi: usize, what: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(v) if (lo..=hi).contains(&v) => Ok(v),
        _ => Err(format!("give {lo} to {hi} {what}, not `{s}`")),
    }
}

/// `--criterion NAME`: one of the criteria dmocc knows.
fn criterion_arg(s: &str) -> Result<String, String> {
    if dmocc::ocp::criteria::CRITERION_NAMES.contains(&s) {
        Ok(s.to_string())
    } else {
        Err(format!(
            "not a criterion; use one of {}",
            dmocc::ocp::criteria::CRITERION_NAMES.join(", ")
        ))
    }
}

/// Runs the command line and returns the process's exit code.
pub fn run() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() {
                exit::USAGE
            } else {
                exit::SUCCESS
            });
        }
    };
    let code = match cli.command {
        Command::Solve(a) => solve::run(a),
        Command::Compare(a) => compare::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Check(a) => check::run(a),
        Command::Plot(a) => plot::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::SolveStart(a) => jobs_worker::run(a),
    };
    ExitCode::from(code)
}

/// The exit code of an Ipopt status.
pub fn status_code(status: dmocc::ipopt::Status) -> u8 {
    use dmocc::ipopt::Status::*;
    match status {
        Succeeded => exit::SUCCESS,
        SolvedToAcceptableLevel => exit::ACCEPTABLE,
        InfeasibleProblemDetected => exit::INFEASIBLE,
        MaximumIterationsExceeded | MaximumCpuTimeExceeded => exit::LIMIT,
        RestorationFailed
        | SearchDirectionBecomesTooSmall
        | DivergingIterates
        | ErrorInStepComputation => exit::NO_PROGRESS,
        UserRequestedStop => exit::INTERRUPTED,
        InvalidNumberDetected => exit::EVALUATION,
        _ => exit::OTHER,
    }
}

/// The default output folder of a scenario: out/<scenario name> (the name made one safe
/// path component, see [`paths::component`]).
pub fn default_out(name: &str) -> PathBuf {
    PathBuf::from("out").join(paths::component(name))
}
