//! Starting trajectories: an inverse-kinematics end posture, a smooth rest-to-rest
//! interpolation, and static gravity compensation torques.
use super::iterate::Iterate;
use super::problem::{OptimalControlProblem, Target};
use crate::mechanics::NodalKinematics;
use nalgebra::{DMatrix, DVector};

/// An end posture u_N within the joint bounds whose body points reach their targets,
/// by damped least squares from `preferred` (min |x(u) - x*|^2 + eps |u - preferred|^2,
/// projected onto the bounds). Returns the posture and its remaining distance \[m\].
pub fn inverse_kinematics(problem: &OptimalControlProblem, preferred: &[f64]) -> (Vec<f64>, f64) {
    let clamp = |u: &mut Vec<f64>| {
        for (v, &(lo, hi)) in u.iter_mut().zip(&problem.joint_bounds) {
            *v = v.clamp(lo, hi);
        }
    };
    let mut u = preferred.to_vec();
    clamp(&mut u);
    match &problem.target {
        Target::None => (u, 0.0),
        Target::Orientation { body, rotation } => {
            // The configuration with the body's directors turned to the target, read back
            // as joint angles (exact for a body on a spherical or free joint).
            let mut q = problem.system.configuration_of(&u);
            let axes = problem.system.bodies()[*body].principal_axes;
            for i in 0..3 {
                let d = rotation * axes.column(i);
                q[12 * body + 3 + 3 * i..12 * body + 6 + 3 * i].copy_from_slice(d.as_slice());
            }
            let mut end = problem.system.joint_angles(&q);
            clamp(&mut end);
            (end, 0.0)
        }
        Target::Configuration(target) => {
            let mut t = target.clone();
            clamp(&mut t);
            (t, 0.0)
        }
        Target::Point { .. } | Target::Points(_) => {
            let targets = problem.target.points();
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
                clamp(&mut trial);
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
    }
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
