//! `dmocc solve --write-nlp`: the scaled NLP that Ipopt is handed at the start, written as
//! DIR/nlp_start.json for the CasADi peer (`benches/peer`), which checks its own problem
//! against it row by row.
//!
//! The NLP is the one [`dmocc::ocp::solve`] builds for the reduced transcription (the
//! lifted form for a rest-node jerk term; another `solver.transcription` is refused, see
//! [`refusal`]), wrapped by [`dmocc::ipopt::Scaled`]: variables
//! x~ = d x, objective s_f J(x), rows s_r g_r(x). The file holds the factors (s_f, s_r, d),
//! the transcription's [`dmocc::ocp::ScalingFactors`], the scaled start x~_0, the scaled
//! bounds, f~(x~_0), g~(x~_0), the number of Jacobian and Hessian nonzeros, the row groups
//! and the Ipopt options of the solve. A bound that is infinite is written as null.
//! `--write-timings` writes DIR/timings.json: the solve's time and its callbacks' times.
//!
//! On a muscle-driven scenario ([`write_muscle_nlp`]) the NLP is the one
//! [`dmocc::ocp::muscle_driven::solve_muscle_driven_with`] hands Ipopt from the default
//! start: [`dmocc::ocp::muscle_driven::MuscleDrivenNlp`] on the reduced transcription,
//! wrapped by [`dmocc::ipopt::Scaled::new`] (d = 1: the muscle solve scales rows and
//! objective only), with its muscle layout beside the factors.
use super::exit;
use dmocc::ipopt::{self, Problem};
use dmocc::ocp::muscle_driven::{default_start, MuscleDrivenNlp, MuscleDrivenProblem, Skeleton};
use dmocc::ocp::solve::TranscriptionKind;
use dmocc::ocp::{Iterate, Transcription};
use serde_json::{json, Value};
use std::path::Path;

/// Which of the peer's files a solve writes besides its solution (`--write-guess`,
/// `--write-nlp`, `--write-timings`).
#[derive(Clone, Copy, Debug, Default)]
pub struct PeerFiles {
    /// DIR/guess.json, the start.
    pub guess: bool,
    /// DIR/nlp_start.json, the scaled NLP at the start.
    pub nlp: bool,
    /// DIR/timings.json, the solve's and its callbacks' times.
    pub timings: bool,
}

/// Why `--write-nlp` is refused on `s` (a bad command line, exit 2): the file holds the
/// reduced transcription's NLP (the one the CasADi peer builds), and `s` solves another
/// (`solver.transcription` redundant or multipliers). The message is located in the file.
pub fn refusal(s: &dmocc::scenario::Scenario) -> Option<String> {
    let kind = match s.options.transcription {
        TranscriptionKind::Reduced => return None,
        TranscriptionKind::Redundant => "redundant",
        TranscriptionKind::Multipliers => "multipliers",
    };
    let e = dmocc::scenario::ScenarioError::invalid(
        s.file.clone(),
        "solver.transcription",
        format!(
            "transcription = \"{kind}\" solves another NLP, and --write-nlp writes the reduced NLP only; set transcription = \"reduced\" or drop --write-nlp"
        ),
    );
    Some(
        match dmocc::scenario::input::read_text(
            Path::new(&s.file),
            dmocc::scenario::input::SCENARIO_LIMIT,
        ) {
            Ok(text) => e.located(&text).to_string(),
            Err(_) => e.to_string(),
        },
    )
}

/// Writes DIR/nlp_start.json for the scenario's problem from `guess`.
pub fn write_nlp(
    dir: &Path,
    s: &dmocc::scenario::Scenario,
    guess: &Iterate,
) -> Result<(), (u8, String)> {
    let fail = |e: dmocc::ocp::ProblemError| {
        (exit::INPUT, super::output::problem_error(s, &e.to_string()))
    };
    let problem = s.problem.clone();
    let lifted = !dmocc::ocp::lifted_jerk::split_rest_jerk(&problem.criterion)
        .0
        .is_empty();
    let plain = Transcription::new(problem.clone(), guess).map_err(fail)?;
    let groups: Vec<Value> = plain
        .row_groups()
        .iter()
        .map(|(first, count, kind)| json!([first, count, kind]))
        .collect();
    let scales = plain.scaling_factors().clone();
    let mut value = if lifted {
        let nlp = dmocc::ocp::lifted_jerk::LiftedJerk::new(problem, guess).map_err(fail)?;
        let d = nlp.variable_scaling();
        dump(&mut ipopt::Scaled::with_variables(nlp, d))
    } else {
        let d = plain.variable_scaling();
        dump(&mut ipopt::Scaled::with_variables(plain, d))
    };
    let settings = dmocc::ocp::solve::prescaled_settings(&s.options.settings);
    value["lifted_jerk"] = json!(lifted);
    value["row_groups"] = json!(groups);
    value["scaling"] = scaling(&scales, json!(scales.objective));
    value["ipopt_options"] = options(&settings);
    write_json(dir, "nlp_start.json", &value)
}

/// Writes DIR/nlp_start.json for the muscle-driven problem `p` of `s` from its default
/// start ([`default_start`]: the torque problem's default guess for u_n, a_n = e_n = 0.05,
/// tau_n the muscles' net torque along it), as the muscle solve hands it to Ipopt: the
/// fields of the torque-driven file (with `variable_factors` all 1), the row groups of the
/// skeleton and of the appended torque, activation and initial-activation rows, and
/// `muscles` (names, M, d, N, where the appended variables and rows begin). `scaling`
/// holds the skeleton's factors (`skeleton_objective` its own objective factor) and, as
/// `objective`, the muscle NLP's s_f.
pub fn write_muscle_nlp(
    dir: &Path,
    s: &dmocc::scenario::Scenario,
    p: &MuscleDrivenProblem,
) -> Result<(), (u8, String)> {
    let fail = |e: dmocc::ocp::ProblemError| {
        (exit::INPUT, super::output::problem_error(s, &e.to_string()))
    };
    let (it, state) = default_start(p);
    let nlp =
        MuscleDrivenNlp::with_transcription(p.clone(), &it, &state, TranscriptionKind::Reduced)
            .map_err(fail)?;
    let groups: Vec<Value> = nlp
        .row_groups()
        .iter()
        .map(|(first, count, kind)| json!([first, count, kind]))
        .collect();
    let Skeleton::Reduced(t) = nlp.skeleton() else {
        unreachable!("the reduced transcription was asked for")
    };
    let scales = t.scaling_factors().clone();
    let l = nlp.layout().clone();
    let mut value = dump(&mut ipopt::Scaled::new(nlp));
    value["lifted_jerk"] = json!(false);
    value["row_groups"] = json!(groups);
    value["scaling"] = scaling(&scales, value["objective_factor"].clone());
    value["scaling"]["skeleton_objective"] = json!(scales.objective);
    value["muscles"] = json!({
        "names": p.muscles.names(),
        "count": l.muscles,
        "dofs": l.dofs,
        "intervals": l.intervals,
        "base_variables": l.base_variables,
        "base_rows": l.base_rows,
        "reserves": l.reserves,
        "criterion": p.criterion_name(),
    });
    let settings = dmocc::ocp::solve::prescaled_settings(&s.options.settings);
    value["ipopt_options"] = options(&settings);
    write_json(dir, "nlp_start.json", &value)
}

/// The transcription's scaling factors as the `scaling` block, with `objective` as given
/// (the skeleton's own factor, or the muscle NLP's s_f).
fn scaling(scales: &dmocc::ocp::ScalingFactors, objective: Value) -> Value {
    json!({
        "objective": objective,
        "dynamics": scales.dynamics,
        "target": scales.target,
        "reference_torque": scales.reference_torque,
        "reference_length": scales.reference_length,
    })
}

/// Writes `value` as DIR/NAME (creating DIR), through a temporary file renamed into place
/// as solution.json is, so that an interrupted write leaves no partial file.
fn write_json(dir: &Path, name: &str, value: &Value) -> Result<(), (u8, String)> {
    let text = serde_json::to_string(value).map_err(|e| (exit::OTHER, e.to_string()))?;
    std::fs::create_dir_all(dir).map_err(|e| {
        (
            exit::OTHER,
            format!("{}: cannot create: {e}", dir.display()),
        )
    })?;
    dmocc::report::solution_file::write_atomically(&dir.join(name), text.as_bytes())
        .map_err(|e| (exit::OTHER, e.to_string()))
}

/// What DIR/timings.json holds: the solve's wall time (all starts and re-solves, not a
/// `--refine`) and its callbacks' counts and times, taken before the solution is written.
#[derive(Clone, Copy, Debug)]
pub struct Timings {
    /// The solve's wall time [s].
    pub solve_seconds: f64,
    /// The callbacks' counts and times.
    pub callbacks: ipopt::CallbackTimes,
}

impl Timings {
    /// The timings of `sol`.
    pub fn of(sol: &dmocc::ocp::solve::OcpSolution) -> Self {
        Timings {
            solve_seconds: sol.solve_seconds,
            callbacks: sol.callback_times,
        }
    }
}

/// Writes DIR/timings.json: the solve's wall time (all starts and re-solves) and the count
/// and time of each NLP callback (objective, gradient, constraints, Jacobian, Hessian).
/// The callers write it after the solution, so that a failure here (exit 9) never costs
/// the solution file.
pub fn write_timings(dir: &Path, timings: &Timings) -> Result<(), (u8, String)> {
    let t = &timings.callbacks;
    let one = |c: &ipopt::CallbackTime| json!([c.count, c.total.as_secs_f64()]);
    let value = json!({
        "solve_seconds": timings.solve_seconds,
        "callback_seconds": t.total().as_secs_f64(),
        "callbacks": {
            "f": one(&t.f),
            "grad_f": one(&t.grad_f),
            "g": one(&t.g),
            "jac_g": one(&t.jac_g),
            "h": one(&t.h),
        },
    });
    write_json(dir, "timings.json", &value)
}

/// The scaled problem at its start: sizes, factors, bounds, x~_0, f~(x~_0), g~(x~_0).
fn dump<P: Problem>(nlp: &mut ipopt::Scaled<P>) -> Value {
    let (n, m) = (nlp.num_variables(), nlp.num_constraints());
    let (mut x_l, mut x_u) = (vec![0.0; n], vec![0.0; n]);
    nlp.variable_bounds(&mut x_l, &mut x_u);
    let (mut g_l, mut g_u) = (vec![0.0; m], vec![0.0; m]);
    nlp.constraint_bounds(&mut g_l, &mut g_u);
    let mut x0 = vec![0.0; n];
    nlp.initial_point(&mut x0);
    let f0 = nlp.objective(&x0, true);
    let mut g0 = vec![0.0; m];
    let g_ok = nlp.constraints(&x0, false, &mut g0);
    let (s_f, s_r, d) = nlp.factors();
    json!({
        "variables": n,
        "constraints": m,
        "jacobian_nonzeros": nlp.jacobian_structure().len(),
        "hessian_nonzeros": nlp.hessian_structure().len(),
        "objective_factor": s_f,
        "row_factors": s_r,
        "variable_factors": d,
        "x0": x0,
        "x_lower": finite(&x_l),
        "x_upper": finite(&x_u),
        "g_lower": finite(&g_l),
        "g_upper": finite(&g_u),
        "f0": f0,
        "g0": if g_ok { json!(g0) } else { Value::Null },
    })
}

/// The values with every non-finite one as null.
fn finite(v: &[f64]) -> Vec<Option<f64>> {
    v.iter().map(|x| x.is_finite().then_some(*x)).collect()
}

/// The Ipopt options the settings set, as \[name, value\] pairs in the order they are set.
fn options(s: &ipopt::Settings) -> Value {
    let mut out = vec![json!(["tol", s.tol]), json!(["max_iter", s.max_iter])];
    if let Some(v) = s.acceptable_tol {
        out.push(json!(["acceptable_tol", v]));
    }
    if let Some(v) = &s.linear_solver {
        out.push(json!(["linear_solver", v]));
    }
    if let Some(v) = s.mu_strategy {
        out.push(json!(["mu_strategy", v.as_str()]));
    }
    if let Some(v) = s.bound_relax_factor {
        out.push(json!(["bound_relax_factor", v]));
    }
    for (k, v) in &s.options {
        let v = match v {
            ipopt::OptionValue::Str(x) => json!(x),
            ipopt::OptionValue::Num(x) => json!(x),
            ipopt::OptionValue::Int(x) => json!(x),
        };
        out.push(json!([k, v]));
    }
    Value::Array(out)
}
