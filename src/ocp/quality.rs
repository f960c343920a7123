//! How well a discrete trajectory resolves the motion it stands for.
//!
//! A discrete optimum can exploit the discretisation: the midpoint rule has roots for
//! large steps that are no physical motion (a body flipping by 180 deg in one step, full
//! turns of a joint angle that the directors cannot see), and on a coarse grid the discrete
//! work-energy balance drifts. [`assess`] measures, on any trajectory of any system:
//! - the discrete work-energy balance: E_N - E_0 against the work of the torques and
//!   dampers with the forcing of the DEL: the interval forces F_n = tau_n - C du_n/dt act
//!   at node n as the impulse dt/2 (F_{n-1} + F_n) (dt/2 F_0 and dt/2 F_{N-1} at the ends),
//!   each doing work with the node's velocity, so that
//!   W = sum_n 1/2 (F^-_n + F^+_n) . (u_{n+1} - u_n), F^-_n = (F_{n-1} + F_n)/2 (F_0 at
//!   n = 0), F^+_n = (F_n + F_{n+1})/2 (F_{N-1} at n = N-1), with
//!   E_n = 1/2 pi_n^T (P^T M P)^{-1}(q_n) pi_n + V(q_n) + V_s(u_n) (springs are in E);
//! - the largest per-step change of every joint coordinate and the rotation angle of every
//!   body from node to node, theta = acos((tr(R_n^T R_{n+1}) - 1) / 2) from the directors;
//! - the windowed replay: from every node, the forward simulation of the next
//!   [`REPLAY_WINDOW`] torques from the node's momentum must reproduce the trajectory.
//!
//! A trajectory is *resolved* when none of the documented thresholds of [`Thresholds`] is
//! exceeded; otherwise [`Quality::warnings`] says which and by how much.
use super::iterate::Iterate;
use super::problem::{OptimalControlProblem, DEFAULT_MAX_STEP_DEG};
use crate::mechanics::{
    simulate, JointKind, MultibodySystem, NewtonSettings, NodalKinematics, ReducedDynamics,
};
use nalgebra::{DMatrix, DVector, Matrix3};
use serde::{Deserialize, Serialize};

/// Steps simulated from every node by the replay.
pub const REPLAY_WINDOW: usize = 10;

/// When a trajectory counts as under-resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct Thresholds {
    /// Largest relative work-energy imbalance. Default 0.01 (1 %).
    pub balance_rel: f64,
    /// Largest rotation of a body, and largest change of a rotational joint coordinate, in
    /// one step \[deg\]. Default [`DEFAULT_MAX_STEP_DEG`] (30 deg).
    pub step_deg: f64,
    /// Largest replay deviation \[rad or m\]. Default 1e-6.
    pub replay: f64,
}

impl Default for Thresholds {
    fn default() -> Self {
        Thresholds {
            balance_rel: 0.01,
            step_deg: DEFAULT_MAX_STEP_DEG,
            replay: 1e-6,
        }
    }
}

/// The discretisation-quality section of a solution.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quality {
    /// Total energy E_n at every node \[J\].
    #[serde(with = "super::numbers::list")]
    pub energy: Vec<f64>,
    /// Work of torques and dampers from t_0 to t_n \[J\].
    #[serde(with = "super::numbers::list")]
    pub work: Vec<f64>,
    /// E_N - E_0 \[J\].
    #[serde(with = "super::numbers::one")]
    pub energy_change: f64,
    /// The work over the whole motion \[J\].
    #[serde(with = "super::numbers::one")]
    pub work_total: f64,
    /// |E_N - E_0 - W| \[J\].
    #[serde(with = "super::numbers::one")]
    pub balance_abs: f64,
    /// balance_abs / max(|E_N - E_0|, |W|, max_n |E_n - E_0|) (0 when all three vanish).
    #[serde(with = "super::numbers::one")]
    pub balance_rel: f64,
    /// The imbalance along the motion, max_n |E_n - E_0 - W_n| \[J\] (0 in files written
    /// before it existed).
    #[serde(default, with = "super::numbers::one")]
    pub balance_max_abs: f64,
    /// balance_max_abs over the same reference as balance_rel.
    #[serde(default, with = "super::numbers::one")]
    pub balance_max_rel: f64,
    /// The node n of the largest imbalance.
    #[serde(default)]
    pub balance_max_node: usize,
    /// |u_{n+1,i} - u_{n,i}| per interval and coordinate (rad, or m for translations).
    #[serde(with = "super::numbers::rows")]
    pub joint_step: Vec<Vec<f64>>,
    /// The largest of each coordinate's steps.
    #[serde(with = "super::numbers::list")]
    pub max_joint_step: Vec<f64>,
    /// Whether each coordinate is a rotation (its steps in rad) or a translation (m).
    pub rotational: Vec<bool>,
    /// Rotation angle of every body from node n to n + 1 \[deg\].
    #[serde(with = "super::numbers::rows")]
    pub body_rotation_deg: Vec<Vec<f64>>,
    /// The largest rotation of each body in one step \[deg\].
    #[serde(with = "super::numbers::list")]
    pub max_body_rotation_deg: Vec<f64>,
    /// Largest deviation of the windowed replay from the trajectory (over the windows whose
    /// simulation converged).
    #[serde(with = "super::numbers::one")]
    pub replay_deviation: f64,
    /// Windows whose forward simulation found no root (another root of the midpoint rule,
    /// or none: a sign of steps too large).
    pub replay_failures: usize,
    /// Windows simulated (0: the replay does not apply, e.g. null-space forcing).
    #[serde(default)]
    pub replay_windows: usize,
    /// The per-step bound in force \[deg\] (None: off).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_bound_deg: Option<f64>,
    /// Steps at the per-step bound: (interval, coordinate) pairs and (interval, body)
    /// pairs whose rotation is at the bound.
    pub step_bound_active: usize,
    /// No threshold exceeded.
    pub resolved: bool,
    /// What is under-resolved, in words with figures; for a muscle-driven solution also
    /// every muscle whose fibre leaves the model's valid ranges
    /// ([`crate::ocp::muscle_driven::validity`]).
    pub warnings: Vec<String>,
}

/// Which degrees of freedom are rotations (revolute and universal angles, rotation-vector
/// components of spherical and free joints) rather than translations (the first three of a
/// free joint's six).
pub fn rotational_dofs(system: &MultibodySystem) -> Vec<bool> {
    let mut out = vec![true; system.dofs()];
    for (j, joint) in system.joints().iter().enumerate() {
        if matches!(joint.kind, JointKind::Free) {
            let first = system.dof_offset(j);
            out[first..first + 3].fill(false);
        }
    }
    out
}

/// The rotation angle between two bodies' director frames \[rad\]:
/// acos((sum_i d_i^a . d_i^b - 1) / 2).
fn rotation_between(qa: &[f64], qb: &[f64], body: usize) -> f64 {
    let frame = |q: &[f64]| Matrix3::from_column_slice(&q[12 * body + 3..12 * body + 12]);
    let trace = (frame(qa).transpose() * frame(qb)).trace();
    ((trace - 1.0) / 2.0).clamp(-1.0, 1.0).acos()
}

/// How the interval controls act at the nodes: as joint torques conjugate to u (the
/// reduced transcription), or through the director-built null space P(q_n) (the redundant
/// transcription: body torques at spherical and free joints).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Forcing {
    /// tau_n enters the reduced DEL as dt/2 (tau_{n-1} + tau_n).
    JointTorques,
    /// tau_n enters P^T(q_n) [..] + dt/2 (tau_{n-1} + tau_n) = 0; in the joint coordinates
    /// that is the impulse B_n^T dt/2 (tau_{n-1} + tau_n) with DF(u_n) = P(q_n) B_n.
    NullSpace,
}

/// B_n with DF(u_n) = P(q_n) B_n (identity for joint torques).
pub(crate) fn forcing_map(
    system: &MultibodySystem,
    node: &NodalKinematics,
    forcing: Forcing,
) -> DMatrix<f64> {
    let d = system.dofs();
    match forcing {
        Forcing::JointTorques => DMatrix::identity(d, d),
        Forcing::NullSpace => {
            let p = system.null_space(node.q.as_slice());
            let ptp = p.tr_mul(&p);
            ptp.cholesky()
                .map(|c| c.solve(&p.tr_mul(&node.jacobian)))
                .unwrap_or_else(|| DMatrix::identity(d, d))
        }
    }
}

/// The interval force F_k = tau_k - C (u_{k+1} - u_k)/dt (C the joint dampers).
pub(crate) fn interval_force(system: &MultibodySystem, it: &Iterate, k: usize) -> DVector<f64> {
    let damping = system.springs().map(|s| &s.damping);
    DVector::from_fn(system.dofs(), |i, _| {
        let du = it.u[k + 1][i] - it.u[k][i];
        it.tau[k][i] - damping.map_or(0.0, |c| c[i]) * du / it.dt
    })
}

/// Energies E_n and cumulative work W_n along the trajectory.
///
/// The interval forces F_n = tau_n - C (u_{n+1} - u_n)/dt act at node n as the impulse
/// I_n = R_n + L_n, with L_n = B_n^T dt/2 F_n (from the interval after the node) and
/// R_n = B_n^T dt/2 F_{n-1} (from the interval before); the momenta are the forced
/// Legendre transforms at the ends, pi_0 = -DF^T D1 L_d - L_0, pi_N = DF^T D2 L_d + R_N,
/// and inside the mean of the unforced ones, (DF^T D2 L_d(q_{n-1}, q_n) - DF^T
/// D1 L_d(q_n, q_{n+1}))/2; the work of
/// an impulse is taken with the node's velocity: (u_{n+1} - u_{n-1})/(2 dt) inside,
/// (u_1 - u_0)/dt and (u_N - u_{N-1})/dt at the ends. A mode F_n = (-1)^n c that the
/// equations of motion do not see does no work.
pub(crate) fn energy_and_work(
    problem: &OptimalControlProblem,
    it: &Iterate,
    forcing: Forcing,
) -> (Vec<f64>, Vec<f64>) {
    let system = &problem.system;
    let dynamics = ReducedDynamics::new(system);
    let (n, d, dt) = (it.intervals(), problem.dofs(), it.dt);
    let force = |k: usize| interval_force(system, it, k);
    let maps: Vec<DMatrix<f64>> = it
        .nodes
        .iter()
        .map(|node| forcing_map(system, node, forcing))
        .collect();
    let left = |k: usize| maps[k].tr_mul(&force(k)) * (0.5 * dt);
    let right = |k: usize| maps[k].tr_mul(&force(k - 1)) * (0.5 * dt);
    // The unforced transforms: the same trajectory with zero torques (dampers included
    // above, so take them out of the unforced part: only L_d and springs remain).
    let unforced = Iterate::new(problem, it.u.clone(), vec![vec![0.0; d]; n]);
    let plain_dynamics = ReducedDynamics {
        damping: DVector::zeros(d),
        ..dynamics
    };
    let plain = unforced.momenta(&plain_dynamics);
    let left_term = crate::mechanics::ReducedTerm::left_momentum(dt);
    // At the ends the forced transforms; inside, the mean of the unforced left and right
    // transforms (a torque mode that alternates from interval to interval, which the DEL
    // does not see, would otherwise shift every node's momentum by +-dt/2 of it).
    let energy: Vec<f64> = (0..=n)
        .map(|k| {
            let pi = if k == 0 {
                DVector::from_column_slice(&plain[0]) - left(0)
            } else if k == n {
                DVector::from_column_slice(&plain[n]) + right(n)
            } else {
                let l = plain_dynamics.value(&left_term, &unforced.around(k, &left_term));
                (DVector::from_column_slice(&plain[k]) + l) * 0.5
            };
            system.discrete_energy(&it.u[k], pi.as_slice())
        })
        .collect();
    let mut work = vec![0.0; n + 1];
    for k in 0..n {
        let du = DVector::from_fn(d, |i, _| it.u[k + 1][i] - it.u[k][i]);
        // Node k's impulse with this interval's half of its velocity, and node k+1's.
        let from_start = if k == 0 {
            left(0).dot(&du) / dt
        } else {
            (right(k) + left(k)).dot(&du) / (2.0 * dt)
        };
        let from_end = if k + 1 == n {
            right(n).dot(&du) / dt
        } else {
            (right(k + 1) + left(k + 1)).dot(&du) / (2.0 * dt)
        };
        work[k + 1] = work[k] + from_start + from_end;
    }
    (energy, work)
}

/// The windowed replay: the largest deviation over the windows that converged, the
/// number of windows that did not, and the number of windows.
fn replay(problem: &OptimalControlProblem, it: &Iterate) -> (f64, usize, usize) {
    let dynamics = ReducedDynamics::new(&problem.system);
    let momenta = it.momenta(&dynamics);
    let n = it.intervals();
    let mut worst = 0.0f64;
    let mut failures = 0;
    for (k, pi) in momenta.iter().enumerate().take(n) {
        let end = (k + REPLAY_WINDOW).min(n);
        match simulate(
            &problem.system,
            it.dt,
            &it.u[k],
            pi,
            &it.tau[k..end],
            &NewtonSettings::default(),
        ) {
            Ok(sim) => {
                for (j, u) in sim.u.iter().enumerate() {
                    for (a, b) in u.iter().zip(&it.u[k + j]) {
                        worst = worst.max((a - b).abs());
                    }
                }
            }
            Err(_) => failures += 1,
        }
    }
    (worst, failures, n)
}

/// The quality section of `it` as a trajectory of `problem` whose controls act as
/// `forcing` says. The replay simulates joint torques; it is skipped (no windows) for
/// null-space forcing.
pub fn assess(
    problem: &OptimalControlProblem,
    it: &Iterate,
    forcing: Forcing,
    thresholds: &Thresholds,
) -> Quality {
    let (energy, work) = energy_and_work(problem, it, forcing);
    let energy_change = energy.last().copied().unwrap_or(0.0) - energy[0];
    let work_total = work.last().copied().unwrap_or(0.0);
    let balance_abs = (energy_change - work_total).abs();
    let excursion = energy
        .iter()
        .map(|e| (e - energy[0]).abs())
        .fold(0.0f64, f64::max);
    // Relative to the energy the motion moves: the net change, the work, or the largest
    // excursion from E_0 (a rest-to-rest motion at one level has no net change).
    let reference = energy_change.abs().max(work_total.abs()).max(excursion);
    let relative = |a: f64| if reference > 0.0 { a / reference } else { 0.0 };
    let balance_rel = relative(balance_abs);
    let (balance_max_node, balance_max_abs) = energy
        .iter()
        .zip(&work)
        .map(|(e, w)| (e - energy[0] - w).abs())
        .enumerate()
        .fold(
            (0, 0.0f64),
            |best, (n, v)| if v > best.1 { (n, v) } else { best },
        );
    let balance_max_rel = relative(balance_max_abs);
    let rotational = rotational_dofs(&problem.system);
    let d = problem.dofs();
    let joint_step: Vec<Vec<f64>> =
        it.u.windows(2)
            .map(|w| (0..d).map(|i| (w[1][i] - w[0][i]).abs()).collect())
            .collect();
    let max_joint_step = (0..d)
        .map(|i| joint_step.iter().map(|s| s[i]).fold(0.0f64, f64::max))
        .collect::<Vec<_>>();
    let bodies = problem.system.bodies().len();
    let body_rotation_deg: Vec<Vec<f64>> = it
        .nodes
        .windows(2)
        .map(|w| {
            (0..bodies)
                .map(|b| rotation_between(w[0].q.as_slice(), w[1].q.as_slice(), b).to_degrees())
                .collect()
        })
        .collect();
    let max_body_rotation_deg = (0..bodies)
        .map(|b| {
            body_rotation_deg
                .iter()
                .map(|s| s[b])
                .fold(0.0f64, f64::max)
        })
        .collect::<Vec<_>>();
    let (replay_deviation, replay_failures, replay_windows) = match forcing {
        Forcing::JointTorques => replay(problem, it),
        Forcing::NullSpace => (0.0, 0, 0),
    };
    // Steps at the per-step bound (to 1e-7 of it): the grid, not the physics, limits them.
    // Body steps at the rotation bound are counted alike (the angle from the trace loses
    // digits near 0 only, far from any bound).
    let step_bound_active = problem.max_step.map_or(0, |bound| {
        let joints = joint_step
            .iter()
            .flat_map(|s| s.iter().zip(&rotational))
            .filter(|(s, rot)| **rot && **s >= bound * (1.0 - 1e-7))
            .count();
        let bodies = body_rotation_deg
            .iter()
            .flatten()
            .filter(|deg| deg.to_radians() >= bound * (1.0 - 1e-6))
            .count();
        joints + bodies
    });
    let mut q = Quality {
        energy,
        work,
        energy_change,
        work_total,
        balance_abs,
        balance_rel,
        balance_max_abs,
        balance_max_rel,
        balance_max_node,
        joint_step,
        max_joint_step,
        rotational,
        body_rotation_deg,
        max_body_rotation_deg,
        replay_deviation,
        replay_failures,
        replay_windows,
        step_bound_deg: problem.max_step.map(f64::to_degrees),
        step_bound_active,
        resolved: true,
        warnings: Vec::new(),
    };
    q.warnings = warnings(problem, &q, thresholds);
    q.resolved = q.warnings.is_empty();
    q
}

/// The warnings of a quality section against the thresholds.
fn warnings(problem: &OptimalControlProblem, q: &Quality, t: &Thresholds) -> Vec<String> {
    let mut out = Vec::new();
    if q.balance_rel > t.balance_rel {
        out.push(format!(
            "work-energy balance off by {:.2} % (energy change {:.4e} J, work {:.4e} J; threshold {} %)",
            100.0 * q.balance_rel,
            q.energy_change,
            q.work_total,
            100.0 * t.balance_rel
        ));
    }
    if q.balance_max_rel > t.balance_rel && q.balance_rel <= t.balance_rel {
        out.push(format!(
            "work-energy balance off by {:.2} % along the motion (|E_n - E_0 - W_n| = {:.4e} J at node {}; threshold {} %)",
            100.0 * q.balance_max_rel,
            q.balance_max_abs,
            q.balance_max_node,
            100.0 * t.balance_rel
        ));
    }
    let names = problem.system.bodies();
    for (b, &deg) in q.max_body_rotation_deg.iter().enumerate() {
        if deg > t.step_deg * (1.0 + 1e-9) {
            out.push(format!(
                "body {} turns {deg:.1} deg in one step (threshold {} deg)",
                names[b].name, t.step_deg
            ));
        }
    }
    for (i, (&s, &rot)) in q.max_joint_step.iter().zip(&q.rotational).enumerate() {
        if rot && s.to_degrees() > t.step_deg * (1.0 + 1e-9) {
            out.push(format!(
                "joint coordinate {i} changes by {:.1} deg in one step (threshold {} deg)",
                s.to_degrees(),
                t.step_deg
            ));
        }
    }
    if q.step_bound_active > 0 {
        out.push(format!(
            "the per-step bound ({:.1} deg) is active on {} steps: the grid limits the motion",
            q.step_bound_deg.unwrap_or(f64::NAN),
            q.step_bound_active
        ));
    }
    if q.replay_failures > 0 {
        out.push(format!(
            "the replay found no nearby root in {} of its windows",
            q.replay_failures
        ));
    }
    if q.replay_deviation > t.replay {
        // A replay that lands on another root of the midpoint rule deviates by a sizeable
        // part of a step; far below one, the deviation is the DEL rows' residual carried
        // forward, which a tighter tol removes.
        let largest_step = q.max_joint_step.iter().cloned().fold(0.0f64, f64::max);
        let hint = if q.replay_deviation < 1e-3 * largest_step {
            ": far below one step, so the DEL rows' residual carried forward, not another \
             root; a tighter `solver.tol` than the one used reduces it"
        } else {
            ""
        };
        out.push(format!(
            "the windowed replay deviates by {:.2e} (threshold {:.0e}){hint}",
            q.replay_deviation, t.replay
        ));
    }
    out
}
