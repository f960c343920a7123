//! Second-order convergence of the midpoint variational integrator.
//!
//! The midpoint discrete Lagrangian approximates the exact discrete Lagrangian (the
//! action along the true motion over one step) to O(dt^3), so the variational integrator
//! and its discrete Legendre transforms are second order: the global error at a fixed time
//! scales as dt^2. The reference is the continuous motion in minimal coordinates,
//! P^T M P udd = - P^T M D^2F[udot, udot] - P^T grad V, integrated with classical RK4 at
//! dt = 1e-5 (its error, of order 1e-5^4, is negligible). Both start from rest at the
//! same pose: the discrete pi_0 = 0 is the continuous momentum at rest. The finger
//! (gravity on, no torques) is released 0.3, 0.2 and 0.1 rad away from its hanging
//! equilibrium, and the errors of u at t = 1 s for dt = 0.01, 0.005, 0.0025, 0.00125 must
//! give observed orders log2(e(dt)/e(dt/2)) within [1.8, 2.2].
//!
//! dt = 0.02 is printed too but not in the asserted range: the finger's fastest
//! small-oscillation mode about the hanging equilibrium (the light distal phalanx, omega
//! printed by the test, 39.9 rad/s) has omega dt = 0.8 there, so the error is not yet
//! asymptotic (measured orders: 1.35 from 0.02 to 0.01, then 1.91, 1.98, 2.00). Note that
//! dt = 0.02 is the step of the spec's N = 50 grid. The second test takes exactly the steps
//! 0.02, 0.01, 0.005, 0.0025 on a double pendulum whose motion they resolve (orders 1.98,
//! 2.00, 2.00).
mod mechanics_support;

use dmocc::mechanics::{simulate, MultibodySystem, NewtonSettings, NodalKinematics};
use mechanics_support::*;
use nalgebra::DVector;

const U0: [f64; 3] = [-std::f64::consts::FRAC_PI_2 + 0.3, 0.2, 0.1];
const T_END: f64 = 1.0;

fn rk4(system: &MultibodySystem, u0: &[f64], h: f64, steps: usize) -> Vec<f64> {
    let d = u0.len();
    let tau = vec![0.0; d];
    // State (u, v); f(u, v) = (v, a(u, v)).
    let f = |u: &[f64], v: &[f64]| -> (Vec<f64>, Vec<f64>) {
        (v.to_vec(), system.acceleration(u, v, &tau))
    };
    let axpy = |x: &[f64], a: f64, y: &[f64]| -> Vec<f64> {
        x.iter().zip(y).map(|(x, y)| x + a * y).collect()
    };
    let (mut u, mut v) = (u0.to_vec(), vec![0.0; d]);
    for _ in 0..steps {
        let (k1u, k1v) = f(&u, &v);
        let (k2u, k2v) = f(&axpy(&u, h / 2.0, &k1u), &axpy(&v, h / 2.0, &k1v));
        let (k3u, k3v) = f(&axpy(&u, h / 2.0, &k2u), &axpy(&v, h / 2.0, &k2v));
        let (k4u, k4v) = f(&axpy(&u, h, &k3u), &axpy(&v, h, &k3v));
        for i in 0..d {
            u[i] += h / 6.0 * (k1u[i] + 2.0 * k2u[i] + 2.0 * k3u[i] + k4u[i]);
            v[i] += h / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
        }
    }
    u
}

/// Small-oscillation angular frequencies about the hanging equilibrium: the generalised
/// eigenvalues of the stiffness D^2F[grad V] against the reduced mass P^T M P.
fn hanging_frequencies(system: &MultibodySystem) -> Vec<f64> {
    let node = NodalKinematics::new(system, &[-std::f64::consts::FRAC_PI_2, 0.0, 0.0]);
    let k = node.hessian_contracted(&DVector::from_vec(system.potential_gradient()));
    let l = system.reduced_mass(&node).cholesky().unwrap().l();
    let li = l.clone().try_inverse().unwrap();
    let a = &li * k * li.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let mut w: Vec<f64> = a.symmetric_eigenvalues().iter().map(|e| e.sqrt()).collect();
    w.sort_by(f64::total_cmp);
    w
}

#[test]
fn midpoint_scheme_is_second_order() {
    let system = finger_with_gravity(gravity(true));
    let omega = hanging_frequencies(&system);
    println!("small-oscillation frequencies about the hanging pose: {omega:.2?} rad/s");
    let start = std::time::Instant::now();
    let h = 1e-5;
    let reference = rk4(&system, &U0, h, (T_END / h).round() as usize);
    // RK4 self-check: halving its step changes u(1) by far less than the errors below.
    let coarse = rk4(&system, &U0, 2e-4, (T_END / 2e-4).round() as usize);
    let rk4_check = amax(
        &coarse
            .iter()
            .zip(&reference)
            .map(|(a, b)| a - b)
            .collect::<Vec<_>>(),
    );
    println!(
        "RK4 reference u(1) = {reference:?} ({:.1} s); |RK4(2e-4) - RK4(1e-5)| = {rk4_check:.2e}",
        start.elapsed().as_secs_f64()
    );
    let steps_list = [0.02, 0.01, 0.005, 0.0025, 0.00125];
    let mut errors = Vec::new();
    println!("{:>8} {:>12} {:>8}", "dt", "error", "order");
    for &dt in &steps_list {
        let n = (T_END / dt).round() as usize;
        let traj = simulate(
            &system,
            dt,
            &U0,
            &[0.0; 3],
            &vec![vec![0.0; 3]; n],
            &NewtonSettings::default(),
        )
        .expect("the finger simulates");
        let diff: Vec<f64> = traj.u[n]
            .iter()
            .zip(&reference)
            .map(|(a, b)| a - b)
            .collect();
        let e = amax(&diff);
        let order = errors
            .last()
            .map(|&prev: &f64| (prev / e).log2())
            .unwrap_or(f64::NAN);
        println!(
            "{dt:>8} {e:>12.4e} {order:>8.3}   omega_max dt = {:.2}",
            omega[omega.len() - 1] * dt
        );
        errors.push(e);
    }
    assert!(
        rk4_check < 1e-3 * errors[errors.len() - 1],
        "RK4 reference too coarse"
    );
    // The asserted orders: from dt = 0.01 on (see the module comment for dt = 0.02).
    for w in errors[1..].windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((1.8..=2.2).contains(&order), "observed order {order}");
    }
    println!("total {:.1} s", start.elapsed().as_secs_f64());
}

/// The steps dt = 0.02, 0.01, 0.005, 0.0025 exactly, on a system whose motion they
/// resolve: a double pendulum of two 0.5 m rods (small-oscillation frequencies about
/// 3 and 8 rad/s, omega dt <= 0.17), released from rest 40 and 30 deg from hanging.
#[test]
fn double_pendulum_is_second_order_from_dt_0_02() {
    use dmocc::mechanics::builder::{SystemBuilder, BASE};
    use dmocc::mechanics::{Matter, Shape};
    let rod = Shape::Cylinder {
        length: 0.5,
        radius: 0.02,
    };
    let mut b = SystemBuilder::new([0.0, 0.0, -9.81]);
    let upper = b.body("upper", rod.clone(), Matter::Mass(1.0)).unwrap();
    let lower = b.body("lower", rod, Matter::Mass(1.0)).unwrap();
    b.revolute("shoulder", BASE, upper, [1.0, 0.0, 0.0]);
    b.revolute("elbow", upper, lower, [1.0, 0.0, 0.0]);
    let system = b.build().unwrap();
    let u0 = [(-90.0f64 + 40.0).to_radians(), 30f64.to_radians()];
    let h = 1e-4;
    let reference = rk4(&system, &u0, h, (T_END / h).round() as usize);
    let mut errors: Vec<f64> = Vec::new();
    for dt in [0.02, 0.01, 0.005, 0.0025] {
        let n = (T_END / dt).round() as usize;
        let traj = simulate(
            &system,
            dt,
            &u0,
            &[0.0; 2],
            &vec![vec![0.0; 2]; n],
            &NewtonSettings::default(),
        )
        .unwrap();
        let e = amax(
            &traj.u[n]
                .iter()
                .zip(&reference)
                .map(|(a, b)| a - b)
                .collect::<Vec<_>>(),
        );
        let order = errors.last().map(|p| (p / e).log2()).unwrap_or(f64::NAN);
        println!("double pendulum dt = {dt:<7} error {e:.4e} order {order:.3}");
        errors.push(e);
    }
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((1.8..=2.2).contains(&order), "observed order {order}");
    }
}
