//! Starting trajectories: an inverse-kinematics end posture, a smooth rest-to-rest
//! interpolation, and static gravity compensation torques.
use super::iterate::Iterate;
use super::problem::{OptimalControlProblem, Target};
use crate::mechanics::NodalKinematics;
use nalgebra::{DMatrix, DVector};

/// An end posture u_N within the joint bounds that meets the target, near `preferred`.
/// Returns the posture and its remaining distance \[m\] (0 for orientation and
/// configuration targets).
///
/// Point targets: damped least squares, min |x(u) - x*|^2 + eps |u - u_k|^2 per step,
/// projected onto the bounds ([`damped_least_squares`]), first from `preferred`; when that
/// does not reach the target (a singular start such as a hanging chain below a target
/// straight above it, where J^T (x - x*) = 0), from the starts of [`ik_starts`]: the
/// preferred posture pushed away from singular postures by +-0.3 rad on every joint, the
/// middle of the bounds and seeded random postures. Of the starts that reach the target
/// (to [`IK_REACHED`]) the posture closest to `preferred` is returned, otherwise the
/// closest approach.
pub fn inverse_kinematics(problem: &OptimalControlProblem, preferred: &[f64]) -> (Vec<f64>, f64) {
    let mut u = preferred.to_vec();
    clamp_to(problem, &mut u);
    match &problem.target {
        Target::None => (u, 0.0),
        Target::Orientation { body, rotation } => {
            (orientation_posture(problem, u, *body, rotation), 0.0)
        }
        Target::Configuration(target) => {
            let mut t = target.clone();
            clamp_to(problem, &mut t);
            (t, 0.0)
        }
        Target::Point { .. } | Target::Points(_) => {
            let first = damped_least_squares(problem, &u);
            if first.1 <= IK_REACHED {
                return first;
            }
            let distance = |v: &[f64]| -> f64 {
                v.iter()
                    .zip(&u)
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
            };
            let mut best = first;
            let mut best_reached: Option<(Vec<f64>, f64)> = None;
            for start in ik_starts(problem, &u) {
                let cand = damped_least_squares(problem, &start);
                if cand.1 <= IK_REACHED {
                    if best_reached
                        .as_ref()
                        .is_none_or(|b| distance(&cand.0) < distance(&b.0))
                    {
                        best_reached = Some(cand);
                    }
                } else if cand.1 < best.1 || best.1.is_nan() {
                    best = cand;
                }
            }
            best_reached.unwrap_or(best)
        }
    }
}

/// The distance \[m\] below which inverse kinematics counts a start as having reached
/// its point targets.
pub const IK_REACHED: f64 = 1e-12;

fn clamp_to(problem: &OptimalControlProblem, u: &mut [f64]) {
    for (v, &(lo, hi)) in u.iter_mut().zip(&problem.joint_bounds) {
        *v = v.clamp(lo, hi);
    }
}

/// The further inverse-kinematics starts, each within the bounds: `preferred` + 0.3 rad
/// (1, -1, 1, ...) and its negative (away from the singular postures of a straight chain),
/// the middle of the bounds (where both are finite) and 8 seeded random postures (uniform
/// in the bounds, clipped to \[-pi, pi\]).
pub fn ik_starts(problem: &OptimalControlProblem, preferred: &[f64]) -> Vec<Vec<f64>> {
    let mut starts = Vec::new();
    for sign in [1.0, -1.0] {
        let mut v: Vec<f64> = preferred
            .iter()
            .enumerate()
            .map(|(i, a)| a + sign * if i % 2 == 0 { 0.3 } else { -0.3 })
            .collect();
        clamp_to(problem, &mut v);
        starts.push(v);
    }
    starts.push(
        problem
            .joint_bounds
            .iter()
            .zip(preferred)
            .map(|(&(lo, hi), &u)| {
                if lo.is_finite() && hi.is_finite() {
                    0.5 * (lo + hi)
                } else {
                    u
                }
            })
            .collect(),
    );
    let mut state: u64 = 0x2545_F491_4F6C_DD1D;
    for _ in 0..8 {
        starts.push(
            problem
                .joint_bounds
                .iter()
                .map(|&(lo, hi)| {
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    let r = (state >> 11) as f64 / (1u64 << 53) as f64;
                    let (lo, hi) = (lo.max(-std::f64::consts::PI), hi.min(std::f64::consts::PI));
                    lo + r * (hi - lo)
                })
                .collect(),
        );
    }
    starts
}

/// Damped least squares towards the point targets from `start` (Levenberg–Marquardt with
/// the step projected onto the bounds): u <- clamp(u + (J^T J + lambda |J|^2 I)^-1
/// (-J^T r)). Returns the posture and |r| \[m\].
pub fn damped_least_squares(problem: &OptimalControlProblem, start: &[f64]) -> (Vec<f64>, f64) {
    let targets = problem.target.points();
    let mut u = start.to_vec();
    clamp_to(problem, &mut u);
    let d = u.len();
    // Stacked residuals and Jacobians of every target point.
    let residual = |u: &[f64]| -> (DVector<f64>, DMatrix<f64>) {
        let node = NodalKinematics::new(&problem.system, u);
        let mut r = DVector::zeros(3 * targets.len());
        let mut j = DMatrix::zeros(3 * targets.len(), d);
        for (k, (point, position)) in targets.iter().enumerate() {
            let x = point.position(node.q.as_slice()) - *position;
            r.rows_mut(3 * k, 3).copy_from(&x);
            j.rows_mut(3 * k, 3).copy_from(&point.jacobian(&node));
        }
        (r, j)
    };
    let mut damping = 1e-3;
    let mut err = f64::INFINITY;
    for _ in 0..200 {
        let (r, j) = residual(&u);
        err = r.norm();
        if err < 1e-14 {
            break;
        }
        let scale = j.norm_squared().max(1e-300);
        let lhs = j.tr_mul(&j) + DMatrix::identity(d, d) * (damping * scale);
        let step = lhs
            .lu()
            .solve(&(-j.tr_mul(&r)))
            .unwrap_or_else(|| DVector::zeros(d));
        let mut trial: Vec<f64> = u.iter().zip(step.iter()).map(|(a, b)| a + b).collect();
        clamp_to(problem, &mut trial);
        let err_t = residual(&trial).0.norm();
        if err_t < err {
            u = trial;
            damping = (damping * 0.3).max(1e-12);
        } else {
            damping *= 10.0;
            if damping > 1e6 {
                break;
            }
        }
    }
    (u, err)
}

/// The posture with body `body`'s geometry frame turned to `rotation`: the directors set
/// to `rotation` A and read back as joint angles (exact for a body on a spherical or free
/// joint). The read-back's rotation vector is undefined in direction at exactly pi; there
/// the joint's rotation vector is recomputed by [`rotation_log_any`].
fn orientation_posture(
    problem: &OptimalControlProblem,
    u: Vec<f64>,
    body: usize,
    rotation: &nalgebra::Matrix3<f64>,
) -> Vec<f64> {
    use crate::mechanics::kinematics::geometry_rotation;
    use crate::mechanics::JointKind;
    let system = &problem.system;
    let mut q = system.configuration_of(&u);
    let axes = system.bodies()[body].principal_axes;
    for i in 0..3 {
        let d = rotation * axes.column(i);
        q[12 * body + 3 + 3 * i..12 * body + 6 + 3 * i].copy_from_slice(d.as_slice());
    }
    let mut end = system.joint_angles(&q);
    let reached = |end: &[f64]| {
        let r = geometry_rotation(system, &system.configuration_of(end), body);
        (r - rotation).abs().max()
    };
    if reached(&end) > 1e-9 {
        if let Some((j, joint)) = system
            .joints()
            .iter()
            .enumerate()
            .find(|(_, joint)| joint.child == body)
        {
            let r_p = match joint.parent {
                None => nalgebra::Matrix3::identity(),
                Some(p) => geometry_rotation(system, &q, p),
            };
            let off = system.dof_offset(j)
                + match joint.kind {
                    JointKind::Free => 3,
                    _ => 0,
                };
            if matches!(joint.kind, JointKind::Spherical | JointKind::Free) {
                let theta = rotation_log_any(&(r_p.transpose() * rotation));
                end[off..off + 3].copy_from_slice(theta.as_slice());
            }
        }
    }
    clamp_to(problem, &mut end);
    end
}

/// A rotation vector theta, |theta| <= pi, with exp(\[theta\]x) = R, also at pi: from
/// R = cos t I + sin t \[a\]x + (1 - cos t) a a^T the axis is the largest column of
/// (R + R^T)/2 - cos t I = (1 - cos t) a a^T, its sign that of vee(R - R^T)/2 = sin t a.
pub fn rotation_log_any(r: &nalgebra::Matrix3<f64>) -> nalgebra::Vector3<f64> {
    let w = 0.5
        * nalgebra::Vector3::new(
            r[(2, 1)] - r[(1, 2)],
            r[(0, 2)] - r[(2, 0)],
            r[(1, 0)] - r[(0, 1)],
        );
    let s = w.norm();
    let c = (0.5 * (r.trace() - 1.0)).clamp(-1.0, 1.0);
    let t = s.atan2(c);
    if c > 0.0 {
        return if s < 1e-300 { w } else { w * (t / s) };
    }
    let b = (r + r.transpose()) * 0.5 - nalgebra::Matrix3::identity() * c;
    let k = (0..3)
        .max_by(|&i, &j| b[(i, i)].total_cmp(&b[(j, j)]))
        .expect("three columns");
    let mut a = b.column(k).into_owned();
    a /= a.norm();
    if a.dot(&w) < 0.0 {
        a = -a;
    }
    a * t
}

/// The smooth rest-to-rest profile s(t) = 10 t^3 - 15 t^4 + 6 t^5 on \[0, 1\].
pub fn smooth_step(t: f64) -> f64 {
    t * t * t * (10.0 - 15.0 * t + 6.0 * t * t)
}

/// The trajectory u_n = u_0 + (u_N - u_0) s(n/N) with static torques
/// tau_n = P^T(q(u_{n+1/2})) grad V + K (u_{n+1/2} - u_r) at the interval midpoints.
pub fn interpolated(problem: &OptimalControlProblem, end: &[f64]) -> Iterate {
    let n = problem.intervals;
    let u0 = &problem.initial.u;
    let u: Vec<Vec<f64>> = (0..=n)
        .map(|k| {
            let s = smooth_step(k as f64 / n as f64);
            u0.iter().zip(end).map(|(a, b)| a + (b - a) * s).collect()
        })
        .collect();
    let tau = (0..n)
        .map(|k| {
            let mid: Vec<f64> = u[k]
                .iter()
                .zip(&u[k + 1])
                .map(|(a, b)| 0.5 * (a + b))
                .collect();
            let mut t = static_torque(problem, &mid);
            for (i, ((lo, hi), v)) in problem.torque_bounds.iter().zip(t.iter_mut()).enumerate() {
                let _ = i;
                *v = v.clamp(*lo, *hi);
            }
            t
        })
        .collect();
    Iterate::new(problem, u, tau)
}

/// The joint torques that hold the system still at u: P^T grad V + K (u - u_r).
pub fn static_torque(problem: &OptimalControlProblem, u: &[f64]) -> Vec<f64> {
    let node = NodalKinematics::new(&problem.system, u);
    let grad = DVector::from_vec(problem.system.potential_gradient());
    let mut t = node.jacobian.tr_mul(&grad);
    if let Some(s) = problem.system.springs() {
        for i in 0..t.len() {
            t[i] += s.stiffness[i] * (u[i] - s.rest[i]);
        }
    }
    t.as_slice().to_vec()
}

/// The default start: inverse kinematics from the initial configuration, interpolated.
pub fn default_guess(problem: &OptimalControlProblem) -> Iterate {
    let (end, _) = inverse_kinematics(problem, &problem.initial.u);
    interpolated(problem, &end)
}
