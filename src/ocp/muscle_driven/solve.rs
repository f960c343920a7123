//! Solving a muscle-driven problem, and what its solution holds.
use super::nlp::MuscleDrivenNlp;
use super::problem::MuscleDrivenProblem;
use super::state::MuscleState;
use crate::actuation::MidpointState;
use crate::ipopt::{CallbackTimes, IterationRecord, Settings, Solver, Status};
use crate::ocp::initial_guess::default_guess;
use crate::ocp::iterate::Iterate;
use crate::ocp::solve::{OcpSolution, SolveError, StartSummary, TranscriptionKind};

/// A solved (or failed) muscle-driven problem.
#[derive(Clone, Debug)]
pub struct MuscleSolution {
    /// Status, objective (the whole criterion), iterations, times, and the trajectory
    /// (u_n, and tau_n the net joint torques of the muscles plus reserves).
    pub solution: OcpSolution,
    /// Activations, excitations, reserves.
    pub state: MuscleState,
    /// Each muscle's force and fibre state at each interval's midpoint (N rows of M).
    pub midpoints: Vec<Vec<MidpointState>>,
    /// Largest residuals of the rows, unscaled: (group, max |residual|).
    pub residuals: Vec<(String, f64)>,
}

/// The activation of the default guess.
pub const GUESS_ACTIVATION: f64 = 0.05;

/// The default start: the torque problem's default guess for u_n, activations and
/// excitations at [`GUESS_ACTIVATION`] (within their bounds), tau_n the muscles' net torque
/// along it (the torque rows hold at the start), no reserves.
pub fn default_start(problem: &MuscleDrivenProblem) -> (Iterate, MuscleState) {
    let base = default_guess(&problem.base);
    let n = problem.base.intervals;
    let m = problem.muscles.len();
    let a0 = GUESS_ACTIVATION
        .clamp(problem.activation_bounds.0, problem.activation_bounds.1)
        .clamp(problem.excitation_bounds.0, problem.excitation_bounds.1);
    let state = MuscleState {
        a: vec![vec![a0; m]; n + 1],
        e: vec![vec![a0; m]; n],
        rho: vec![vec![0.0; problem.base.dofs()]; n],
    };
    let dt = problem.base.dt();
    let tau = (0..n)
        .map(|k| {
            problem.muscles.interval_net_force(
                &base.u[k],
                &base.u[k + 1],
                &state.a[k],
                &state.a[k + 1],
                dt,
            )
        })
        .collect();
    (Iterate::new(&problem.base, base.u.clone(), tau), state)
}

/// Each muscle's force and fibre state at each interval's midpoint.
pub fn midpoint_states(
    problem: &MuscleDrivenProblem,
    it: &Iterate,
    s: &MuscleState,
) -> Vec<Vec<MidpointState>> {
    let dt = problem.base.dt();
    (0..problem.base.intervals)
        .map(|n| {
            (0..problem.muscles.len())
                .map(|m| {
                    problem.muscles.midpoint_state(
                        m,
                        &it.u[n],
                        &it.u[n + 1],
                        s.a[n][m],
                        s.a[n + 1][m],
                        dt,
                    )
                })
                .collect()
        })
        .collect()
}

/// The largest unscaled residual of every row group at x: the torque transcription's
/// (reduced: del, initial_momentum, final_momentum, target; redundant: holonomic too) and
/// the appended ones (torque, activation, initial_activation).
pub fn residual_summary(nlp: &MuscleDrivenNlp, x: &[f64]) -> Vec<(String, f64)> {
    let l = nlp.layout();
    let mut out = nlp.skeleton().residual_groups(&x[..l.base_variables]);
    let r = nlp.muscle_residuals(x);
    let torque = l.intervals * l.dofs;
    let activation = l.intervals * l.muscles;
    let worst = |v: &[f64]| v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    out.push(("torque".into(), worst(&r[..torque])));
    out.push(("activation".into(), worst(&r[torque..torque + activation])));
    out.push((
        "initial_activation".into(),
        worst(&r[torque + activation..]),
    ));
    out
}

/// Solves on the reduced transcription from the default start (or `start`), `progress`
/// called every iteration.
pub fn solve_muscle_driven(
    problem: &MuscleDrivenProblem,
    start: Option<(&Iterate, &MuscleState)>,
    settings: &Settings,
    progress: &mut dyn FnMut(&IterationRecord) -> bool,
) -> Result<MuscleSolution, SolveError> {
    solve_muscle_driven_with(
        problem,
        start,
        settings,
        TranscriptionKind::Reduced,
        progress,
    )
}

/// Solves on the given torque transcription (reduced or redundant, as the scenario's
/// `[solver] transcription` says) from the default start (or `start`), `progress` called
/// every iteration. The solution's trajectory is in joint angles either way (read back
/// from the directors on the redundant transcription).
pub fn solve_muscle_driven_with(
    problem: &MuscleDrivenProblem,
    start: Option<(&Iterate, &MuscleState)>,
    settings: &Settings,
    kind: TranscriptionKind,
    progress: &mut dyn FnMut(&IterationRecord) -> bool,
) -> Result<MuscleSolution, SolveError> {
    let (it0, s0) = match start {
        Some((it, s)) => (it.clone(), s.clone()),
        None => default_start(problem),
    };
    // Ipopt sees the scaled NLP (every tolerance relative to the problem's scales).
    let mut scaled = crate::ipopt::Scaled::new(MuscleDrivenNlp::with_transcription(
        problem.clone(),
        &it0,
        &s0,
        kind,
    )?);
    let (status, x, iterations, seconds, history, times, error) =
        match Solver::new(crate::ocp::solve::prescaled_settings(settings))
            .solve_with_callback(&mut scaled, |r| progress(r))
        {
            Ok(sol) => (
                sol.status,
                scaled.unscale(&sol.x),
                sol.iterations,
                sol.wall_time.as_secs_f64(),
                sol.history,
                sol.callback_times,
                None,
            ),
            Err(
                e @ (crate::ipopt::Error::CallbackPanicked { .. }
                | crate::ipopt::Error::NonFiniteValue { .. }),
            ) => (
                Status::InvalidNumberDetected,
                scaled.inner.start().to_vec(),
                0,
                0.0,
                Vec::new(),
                CallbackTimes::default(),
                Some(e.to_string()),
            ),
            Err(e) => return Err(e.into()),
        };
    let nlp = scaled.inner;
    let trajectory = nlp.iterate(&x);
    let state = nlp.muscle_state(&x);
    let objective = nlp.muscle_objective(&x) + nlp.skeleton_objective(&x);
    let residuals = residual_summary(&nlp, &x);
    let midpoints = midpoint_states(problem, &trajectory, &state);
    let success = status.is_success();
    let mut quality = crate::ocp::quality::assess(
        &problem.base,
        &trajectory,
        kind.forcing(),
        &Default::default(),
    );
    quality.warnings.extend(super::validity::fibre_warnings(
        &problem.muscles.names(),
        &midpoints,
    ));
    Ok(MuscleSolution {
        solution: OcpSolution {
            criterion: problem.criterion_name(),
            status,
            objective,
            iterations,
            solve_seconds: seconds,
            callback_times: times,
            trajectory,
            history,
            starts: StartSummary {
                tried: 1,
                converged: usize::from(success),
                reached_best: usize::from(success),
                best: 0,
                objectives: vec![objective],
                interrupted: status == Status::UserRequestedStop,
            },
            error,
            quality,
            scale_check: Default::default(),
            // The physical KKT check covers the torque-driven transcriptions only.
            kkt: Default::default(),
            transcription: kind,
        },
        state,
        midpoints,
        residuals,
    })
}
