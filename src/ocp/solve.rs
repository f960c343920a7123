//! Solving a DMOCC problem with Ipopt: one start or several, and the checked solution.
use super::criteria::{criterion_by_name, Context, Criterion};
use super::initial_guess::{default_guess, interpolated, inverse_kinematics};
use super::iterate::Iterate;
use super::multipliers::MultiplierTranscription;
use super::problem::{OptimalControlProblem, ProblemError};
use super::redundant::RedundantTranscription;
use super::transcription::Transcription;
use crate::ipopt::{self, CallbackTimes, IterationRecord, Settings, Solver, Status};
use thiserror::Error;

/// Why a solve could not produce an iterate.
#[derive(Debug, Error)]
pub enum SolveError {
    /// The problem is not well formed.
    #[error(transparent)]
    Problem(#[from] ProblemError),
    /// Ipopt refused the NLP or a callback failed.
    #[error("ipopt: {0}")]
    Ipopt(#[from] ipopt::Error),
}

/// How to solve.
#[derive(Clone, Debug, PartialEq)]
pub struct SolveOptions {
    /// Ipopt settings, applied to the scaled NLP (Ipopt sees the problem with the
    /// transcription's scaling already applied, so every tolerance is relative to the
    /// problem's own scales). The defaults of [`SolveOptions::default`]: tol 1e-8 (the jerk
    /// criteria stall at about 2e-9 scaled dual infeasibility), constr_viol_tol 1e-12 (1e-10,
    /// relative, on the scaled NLP: see [`prescaled_settings`]),
    /// bound_relax_factor 0 (bounds hold exactly in the result),
    /// mu_strategy adaptive, max_iter 3000.
    pub settings: Settings,
    /// Number of starts: the default guess plus `starts - 1` others. Default 1.
    pub starts: usize,
    /// Seed of the random starts. Default 1.
    pub seed: u64,
    /// The transcription. Default reduced.
    pub transcription: TranscriptionKind,
}

impl Default for SolveOptions {
    fn default() -> Self {
        let settings = Settings {
            tol: 1e-8,
            max_iter: 3000,
            bound_relax_factor: Some(0.0),
            mu_strategy: Some(ipopt::MuStrategy::Adaptive),
            ..Settings::default()
        }
        .with_option("constr_viol_tol", DIRECT_CONSTR_VIOL_TOL)
        .with_option("bound_push", 1e-8)
        .with_option("bound_frac", 1e-8);
        SolveOptions {
            settings,
            starts: 1,
            seed: 1,
            transcription: TranscriptionKind::Reduced,
        }
    }
}

/// A solved (or failed) DMOCC problem, in physical units.
#[derive(Clone, Debug)]
pub struct OcpSolution {
    /// The criterion's name.
    pub criterion: String,
    /// Ipopt's status.
    pub status: Status,
    /// The objective J (unscaled).
    pub objective: f64,
    /// Ipopt iterations.
    pub iterations: usize,
    /// Wall time of the solve(s) \[s\].
    pub solve_seconds: f64,
    /// Time spent in the NLP callbacks (part of `solve_seconds`), summed over the starts.
    pub callback_times: CallbackTimes,
    /// The trajectory.
    pub trajectory: Iterate,
    /// Ipopt's per-iteration history of the best start.
    pub history: Vec<IterationRecord>,
    /// Starts tried and how many reached the best objective (to 1e-6 relative).
    pub starts: StartSummary,
    /// The evaluation error that stopped the solve (a callback that panicked or produced a
    /// non-finite number); the trajectory is then the last point evaluated with finite
    /// numbers and the status `InvalidNumberDetected`.
    pub error: Option<String>,
    /// How well the trajectory resolves the motion (work-energy balance, largest steps,
    /// replay) and whether it counts as resolved.
    pub quality: super::quality::Quality,
    /// The check of the solve's scales in physical units (and the re-solves it caused).
    pub scale_check: ScaleCheck,
    /// The first-order (KKT) residuals in physical units with the solution's own scales.
    pub kkt: super::kkt_check::PhysicalKkt,
    /// The transcription that produced the solution (how its controls act: see
    /// [`OcpSolution::momenta`]).
    pub transcription: TranscriptionKind,
}

/// What a multi-start found.
#[derive(Clone, Debug, PartialEq)]
pub struct StartSummary {
    /// Starts tried.
    pub tried: usize,
    /// Starts that converged.
    pub converged: usize,
    /// Starts that reached the best objective to 1e-6 relative.
    pub reached_best: usize,
    /// Index of the best start (0: the default guess).
    pub best: usize,
    /// Objective of every start (NaN for failures).
    pub objectives: Vec<f64>,
    /// Whether the user stopped the multi-start (Ctrl-C) before its last start.
    pub interrupted: bool,
}

/// Which transcription a solve uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TranscriptionKind {
    /// Joint angles u_n with q_n = F(u_n) ([`Transcription`]); torques conjugate to u.
    #[default]
    Reduced,
    /// Director coordinates q_n with g(q_n) = 0 ([`RedundantTranscription`]); torques
    /// conjugate to the director-built null space (body torques at spherical and free
    /// joints).
    Redundant,
    /// Director coordinates q_n with the constraint forces' multipliers lambda_n
    /// ([`MultiplierTranscription`]): the reduced problem's solutions, with O(bodies)
    /// non-zeros per node; torques conjugate to u as in the reduced one.
    Multipliers,
}

impl TranscriptionKind {
    /// How the controls of this transcription act on the system.
    pub fn forcing(self) -> super::quality::Forcing {
        match self {
            TranscriptionKind::Reduced => super::quality::Forcing::JointTorques,
            TranscriptionKind::Redundant => super::quality::Forcing::NullSpace,
            TranscriptionKind::Multipliers => super::quality::Forcing::JointTorques,
        }
    }
}

/// What one Ipopt run returned: its status, point and statistics, or the evaluation
/// error that stopped it.
struct Run {
    status: Status,
    x: Option<Vec<f64>>,
    /// The multipliers of the unscaled problem at x.
    multipliers: Option<super::kkt_check::Multipliers>,
    iterations: usize,
    seconds: f64,
    history: Vec<IterationRecord>,
    callback_times: CallbackTimes,
    error: Option<String>,
}

/// The settings for a problem handed to Ipopt already scaled ([`ipopt::Scaled`]): Ipopt's
/// own scaling off (`nlp_scaling_method = none`) unless the settings choose one.
/// The default constr_viol_tol of [`SolveOptions`] (absolute, for a problem that Ipopt
/// scales itself) becomes [`PRESCALED_CONSTR_VIOL_TOL`] on the scaled NLP, where it is
/// relative; any other value is kept.
pub fn prescaled_settings(settings: &Settings) -> Settings {
    let mut s = settings.clone();
    for (k, v) in s.options.iter_mut() {
        if k == "constr_viol_tol" && *v == ipopt::OptionValue::from(DIRECT_CONSTR_VIOL_TOL) {
            *v = ipopt::OptionValue::from(PRESCALED_CONSTR_VIOL_TOL);
        }
    }
    if !s.options.iter().any(|(k, _)| k == "nlp_scaling_method") {
        s = s.with_option("nlp_scaling_method", "none");
    }
    s
}

/// constr_viol_tol of [`SolveOptions::default`] for a direct solve (Ipopt's user scaling:
/// absolute on the unscaled rows).
pub const DIRECT_CONSTR_VIOL_TOL: f64 = 1e-12;

/// constr_viol_tol on the scaled NLP of [`solve`] (relative to the rows' own scales).
pub const PRESCALED_CONSTR_VIOL_TOL: f64 = 1e-10;

/// Runs Ipopt on the scaled problem (so that every tolerance is relative to the problem's
/// own scales) and returns the unscaled point.
fn run_ipopt<P: ipopt::Problem>(
    nlp: &mut ipopt::Scaled<P>,
    settings: &Settings,
    progress: &mut dyn FnMut(&IterationRecord) -> bool,
) -> Result<Run, SolveError> {
    match Solver::new(prescaled_settings(settings)).solve_with_callback(nlp, |r| progress(r)) {
        Ok(sol) => Ok(Run {
            status: sol.status,
            x: Some(nlp.unscale(&sol.x)),
            multipliers: Some(super::kkt_check::Multipliers::from_scaled(
                nlp.factors(),
                &sol.lambda,
                &sol.z_l,
                &sol.z_u,
            )),
            iterations: sol.iterations,
            seconds: sol.wall_time.as_secs_f64(),
            history: sol.history,
            callback_times: sol.callback_times,
            error: None,
        }),
        Err(e @ (ipopt::Error::CallbackPanicked { .. } | ipopt::Error::NonFiniteValue { .. })) => {
            Ok(Run {
                status: Status::InvalidNumberDetected,
                x: None,
                multipliers: None,
                iterations: 0,
                seconds: 0.0,
                history: Vec::new(),
                callback_times: CallbackTimes::default(),
                error: Some(e.to_string()),
            })
        }
        Err(e) => Err(e.into()),
    }
}

/// Solves from `start` with the reduced transcription, `progress` called every iteration.
pub fn solve_from(
    problem: &OptimalControlProblem,
    start: &Iterate,
    settings: &Settings,
    progress: &mut dyn FnMut(&IterationRecord) -> bool,
) -> Result<OcpSolution, SolveError> {
    solve_from_with(
        problem,
        start,
        settings,
        TranscriptionKind::Reduced,
        progress,
    )
}

/// Solves from `start` with the given transcription. The result is always a trajectory in
/// joint angles (read back from the directors for the redundant transcription); after an
/// evaluation error it is the last point evaluated with finite numbers (the reduced
/// transcription) or the start (the redundant one).
///
/// After a success the scales are checked in physical units: the NLP was scaled by the
/// magnitudes of the start (the torques it needs, the criterion's value and sensitivity);
/// when those of the solution differ by more than [`RESCALE_RATIO`], Ipopt's tolerances
/// meant something else at the solution than at the start, and the problem is solved
/// again from the solution with its own scales (at most twice). [`ScaleCheck`] records it.
pub fn solve_from_with(
    problem: &OptimalControlProblem,
    start: &Iterate,
    settings: &Settings,
    kind: TranscriptionKind,
    progress: &mut dyn FnMut(&IterationRecord) -> bool,
) -> Result<OcpSolution, SolveError> {
    let mut sol = solve_once(problem, start, settings, kind, progress)?;
    for _ in 0..2 {
        let settled = sol.scale_check.scale_ratio <= RESCALE_RATIO && sol.kkt.passed;
        if !sol.status.is_success() || settled {
            break;
        }
        let again = solve_once(problem, &sol.trajectory, settings, kind, progress)?;
        let mut check = sol.scale_check.clone();
        check.resolves += 1;
        check.objective_change = (again.objective - sol.objective) / sol.objective.abs();
        check.scale_ratio = again.scale_check.scale_ratio;
        let (iterations, seconds) = (sol.iterations, sol.solve_seconds);
        sol = again;
        sol.iterations += iterations;
        sol.solve_seconds += seconds;
        sol.scale_check = check;
    }
    if sol.status.is_success() && !sol.kkt.passed {
        sol.quality.warnings.push(format!(
            "not a first-order point in physical units: stationarity {:.1e}, feasibility {:.1e} (thresholds {:.0e}, {:.0e})",
            sol.kkt.stationarity, sol.kkt.feasibility, sol.kkt.thresholds.0, sol.kkt.thresholds.1
        ));
        sol.quality.resolved = false;
    }
    Ok(sol)
}

/// The ratio above which the scales of a solution and of its start count as different.
pub const RESCALE_RATIO: f64 = 10.0;

/// The physical check of a solve's scales.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ScaleCheck {
    /// The largest ratio (>= 1) between the scales of the start and of the solution: the
    /// reference torque and the objective's scale.
    #[serde(with = "super::numbers::one")]
    pub scale_ratio: f64,
    /// How many times the problem was solved again with the solution's scales.
    pub resolves: usize,
    /// The relative change of the objective by the last re-solve (0: none).
    #[serde(with = "super::numbers::one")]
    pub objective_change: f64,
}

/// max(r, 1/r) over the ratios of the reference torque and of the objective scale between
/// the scales of a start and of a solution.
fn scale_ratio(
    sa: &super::transcription::ScalingFactors,
    sb: &super::transcription::ScalingFactors,
) -> f64 {
    let r = |x: f64, y: f64| {
        let q = (x / y).abs();
        if q.is_finite() && q > 0.0 {
            q.max(1.0 / q)
        } else {
            f64::INFINITY
        }
    };
    r(sa.reference_torque, sb.reference_torque).max(r(sa.objective, sb.objective))
}

/// The physical check of one run: the NLP of the same kind built from the solution (its own
/// scales), the ratio of its scales to the start's, and the KKT residuals of the run's
/// point and multipliers measured with them.
fn physical_check(
    problem: &OptimalControlProblem,
    kind: TranscriptionKind,
    lifted: bool,
    start_scales: &super::transcription::ScalingFactors,
    run: &Run,
    solution: &Iterate,
) -> Result<(f64, super::kkt_check::PhysicalKkt), SolveError> {
    let (Some(x), Some(mult)) = (&run.x, &run.multipliers) else {
        return Ok((1.0, Default::default()));
    };
    let (scales, kkt) = match kind {
        TranscriptionKind::Reduced if lifted => {
            let nlp = super::lifted_jerk::LiftedJerk::new(problem.clone(), solution)?;
            let scales = nlp.inner().scaling_factors().clone();
            let d = nlp.variable_scaling();
            (
                scales,
                kkt_in(ipopt::Scaled::with_variables(nlp, d), x, mult),
            )
        }
        TranscriptionKind::Reduced => {
            let nlp = Transcription::new(problem.clone(), solution)?;
            let scales = nlp.scaling_factors().clone();
            let d = nlp.variable_scaling();
            (
                scales,
                kkt_in(ipopt::Scaled::with_variables(nlp, d), x, mult),
            )
        }
        TranscriptionKind::Redundant => {
            let scales = Transcription::new(problem.clone(), solution)?
                .scaling_factors()
                .clone();
            let nlp = RedundantTranscription::new(problem.clone(), solution)?;
            (scales, kkt_in(ipopt::Scaled::new(nlp), x, mult))
        }
        TranscriptionKind::Multipliers => {
            let nlp = MultiplierTranscription::new(problem.clone(), solution)?;
            let scales = nlp.scaling_factors().clone();
            let d = nlp.variable_scaling();
            (
                scales,
                kkt_in(ipopt::Scaled::with_variables(nlp, d), x, mult),
            )
        }
    };
    Ok((scale_ratio(start_scales, &scales), kkt.unwrap_or_default()))
}

/// The physical KKT residuals of (x, mult) in the unscaled problem inside `s`, measured
/// with the factors of `s`.
fn kkt_in<P: ipopt::Problem>(
    mut s: ipopt::Scaled<P>,
    x: &[f64],
    mult: &super::kkt_check::Multipliers,
) -> Option<super::kkt_check::PhysicalKkt> {
    let (f, r, d) = s.factors();
    let (r, d) = (r.to_vec(), d.to_vec());
    super::kkt_check::physical_kkt(&mut s.inner, (f, &r, &d), x, mult)
}

/// One Ipopt run of `nlp` with the variable factors `d`, and the trajectory it reached
/// (`start` when it reached none).
fn run_with_variables<P: ipopt::Problem>(
    nlp: P,
    d: Vec<f64>,
    scales: super::transcription::ScalingFactors,
    settings: &Settings,
    progress: &mut dyn FnMut(&IterationRecord) -> bool,
    start: &Iterate,
    iterate: impl Fn(&P, &[f64]) -> Iterate,
) -> Result<(Run, Iterate, super::transcription::ScalingFactors), SolveError> {
    let mut scaled = ipopt::Scaled::with_variables(nlp, d);
    let run = run_ipopt(&mut scaled, settings, progress)?;
    let it = match &run.x {
        Some(x) => iterate(&scaled.inner, x),
        None => start.clone(),
    };
    Ok((run, it, scales))
}

/// One Ipopt solve from `start`, with the scales of `start`.
fn solve_once(
    problem: &OptimalControlProblem,
    start: &Iterate,
    settings: &Settings,
    kind: TranscriptionKind,
    progress: &mut dyn FnMut(&IterationRecord) -> bool,
) -> Result<OcpSolution, SolveError> {
    let lift = !super::lifted_jerk::split_rest_jerk(&problem.criterion)
        .0
        .is_empty();
    let (run, mut trajectory, start_scales) = match kind {
        // min_jerk: its third differences lifted into variables (see `lifted_jerk`).
        TranscriptionKind::Reduced if lift => {
            let nlp = super::lifted_jerk::LiftedJerk::new(problem.clone(), start)?;
            let scales = nlp.inner().scaling_factors().clone();
            let d = nlp.variable_scaling();
            run_with_variables(nlp, d, scales, settings, progress, start, |n, x| {
                n.iterate(x)
            })?
        }
        TranscriptionKind::Reduced => {
            let nlp = Transcription::new(problem.clone(), start)?;
            let scales = nlp.scaling_factors().clone();
            let d = nlp.variable_scaling();
            let mut scaled = ipopt::Scaled::with_variables(nlp, d);
            let run = run_ipopt(&mut scaled, settings, progress)?;
            let nlp = &scaled.inner;
            let x = match (&run.x, nlp.last_good_point()) {
                (Some(x), _) => x.clone(),
                (None, Some(good)) => good.to_vec(),
                (None, None) => {
                    let mut x = vec![0.0; nlp.layout().len()];
                    start.to_x(nlp.layout(), &mut x);
                    x
                }
            };
            let it = nlp.iterate(&x);
            (run, it, scales)
        }
        TranscriptionKind::Redundant => {
            let scales = Transcription::new(problem.clone(), start)?
                .scaling_factors()
                .clone();
            let mut scaled =
                ipopt::Scaled::new(RedundantTranscription::new(problem.clone(), start)?);
            let run = run_ipopt(&mut scaled, settings, progress)?;
            let nlp = &scaled.inner;
            let it = match &run.x {
                Some(x) => Iterate::new(problem, nlp.joint_angles(x), nlp.torques(x)),
                None => start.clone(),
            };
            (run, it, scales)
        }
        TranscriptionKind::Multipliers => {
            let nlp = MultiplierTranscription::new(problem.clone(), start)?;
            let scales = nlp.scaling_factors().clone();
            let d = nlp.variable_scaling();
            run_with_variables(nlp, d, scales, settings, progress, start, |n, x| {
                n.iterate(x)
            })?
        }
    };
    let (scale_ratio, kkt) = if run.status.is_success() {
        physical_check(problem, kind, lift, &start_scales, &run, &trajectory)?
    } else {
        (1.0, Default::default())
    };
    clamp_to_bounds(problem, &mut trajectory);
    let dynamics = crate::mechanics::ReducedDynamics::new(&problem.system);
    let ctx = Context {
        system: &problem.system,
        dynamics: &dynamics,
    };
    let objective = problem.criterion.value(&ctx, &trajectory);
    let status = run.status;
    let quality = super::quality::assess(
        problem,
        &trajectory,
        kind.forcing(),
        &super::quality::Thresholds::default(),
    );
    Ok(OcpSolution {
        quality,
        scale_check: ScaleCheck {
            scale_ratio,
            ..ScaleCheck::default()
        },
        kkt,
        transcription: kind,
        criterion: problem.criterion.name(),
        status,
        objective,
        iterations: run.iterations,
        solve_seconds: run.seconds,
        callback_times: run.callback_times,
        trajectory,
        history: run.history,
        starts: StartSummary {
            tried: 1,
            converged: usize::from(status.is_success()),
            reached_best: usize::from(status.is_success()),
            best: 0,
            objectives: vec![objective],
            interrupted: status == Status::UserRequestedStop,
        },
        error: run.error,
    })
}

/// Guards against rounding: Ipopt with bound_relax_factor = 0 keeps iterates inside the
/// bounds; this only removes a violation of the order of the last bit.
fn clamp_to_bounds(problem: &OptimalControlProblem, it: &mut Iterate) {
    let mut changed = false;
    for un in it.u.iter_mut().skip(usize::from(!problem.initial.free)) {
        for (v, &(lo, hi)) in un.iter_mut().zip(&problem.joint_bounds) {
            let c = v.clamp(lo, hi);
            changed |= c != *v;
            *v = c;
        }
    }
    for tn in it.tau.iter_mut() {
        for (v, &(lo, hi)) in tn.iter_mut().zip(&problem.torque_bounds) {
            let c = v.clamp(lo, hi);
            changed |= c != *v;
            *v = c;
        }
    }
    if changed {
        *it = Iterate::new(problem, it.u.clone(), it.tau.clone());
    }
}

/// The starting trajectories of a multi-start: the default guess, then inverse-kinematics
/// end postures from other preferred postures (spread over the joint ranges), each
/// interpolated, with smooth random perturbations of the interior nodes.
pub fn starting_guesses(problem: &OptimalControlProblem, count: usize, seed: u64) -> Vec<Iterate> {
    let mut out = vec![default_guess(problem)];
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut rand = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let n = problem.intervals;
    for _ in 1..count {
        let preferred: Vec<f64> = problem
            .joint_bounds
            .iter()
            .map(|&(lo, hi)| {
                let (lo, hi) = (lo.max(-3.0), hi.min(3.0));
                lo + rand() * (hi - lo)
            })
            .collect();
        let (end, _) = inverse_kinematics(problem, &preferred);
        let mut guess = interpolated(problem, &end);
        // A smooth bump sin(pi t) with a random amplitude per joint, inside the bounds.
        let amp: Vec<f64> = problem
            .joint_bounds
            .iter()
            .map(|&(lo, hi)| 0.25 * (rand() - 0.5) * (hi.min(3.0) - lo.max(-3.0)))
            .collect();
        let mut u = guess.u.clone();
        for (k, un) in u.iter_mut().enumerate().take(n).skip(1) {
            let s = (std::f64::consts::PI * k as f64 / n as f64).sin();
            for (i, v) in un.iter_mut().enumerate() {
                let (lo, hi) = problem.joint_bounds[i];
                *v = (*v + amp[i] * s).clamp(lo, hi);
            }
        }
        guess = Iterate::new(problem, u, guess.tau.clone());
        out.push(guess);
    }
    out
}

/// Solves with `options.starts` starts and keeps the best converged one (every start is
/// tried: no early stop; see [`super::multistart::solve_multi`]).
pub fn solve(
    problem: &OptimalControlProblem,
    start: Option<&Iterate>,
    options: &SolveOptions,
    progress: &mut dyn FnMut(usize, &IterationRecord) -> bool,
) -> Result<OcpSolution, SolveError> {
    super::multistart::solve_multi(problem, start, options, None, progress).map(|(s, _)| s)
}

/// The value of every named criterion on a trajectory (the cross table's rows).
pub fn evaluate_criteria(
    problem: &OptimalControlProblem,
    it: &Iterate,
    names: &[&str],
) -> Vec<(String, f64)> {
    let dynamics = crate::mechanics::ReducedDynamics::new(&problem.system);
    let ctx = Context {
        system: &problem.system,
        dynamics: &dynamics,
    };
    let point = problem.target.first_point();
    names
        .iter()
        .filter_map(|name| {
            let term = criterion_by_name(name, point)?;
            Some((name.to_string(), Criterion::single(term).value(&ctx, it)))
        })
        .collect()
}
