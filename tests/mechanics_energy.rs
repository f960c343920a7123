//! Energy behaviour of the midpoint variational integrator on the unforced finger.
//!
//! A variational integrator is symplectic: it exactly conserves a modified energy close to
//! the true one, so the energy error of the discrete motion stays bounded (it oscillates
//! with an amplitude of order dt^2) for exponentially long times instead of drifting.
//! The finger is released from rest at a raised pose with gravity on and no torques, and
//! simulated for 100,000 steps (1000 s, thousands of swings of a chaotic triple
//! pendulum). Its energy E_n = 1/2 pi_n^T (P^T M P)^{-1} pi_n + V(F(u_n)) (the potential is
//! relative to the MCP height) is compared with E_0 = V(F(u_0)), and the error is measured
//! relative to the energy available for motion, E_0 - V_min, with V_min the potential of
//! the finger hanging straight down (u = (-pi/2, 0, 0)). The error must stay below a
//! bound and show no drift (the mean over the last 10% of the run equals the mean over the
//! first 10% up to a small amount). For contrast, explicit Euler in the same minimal
//! coordinates at the same step gains energy every step and is far off after a short run.
mod mechanics_support;

use dmocc::mechanics::{simulate, MultibodySystem, NewtonSettings, NodalKinematics};
use mechanics_support::*;
use nalgebra::DVector;
use std::time::Instant;

const DT: f64 = 0.01;
/// Raised 0.4 rad (proximal), 0.3 and 0.2 rad (medial, distal) from the hanging
/// equilibrium u = (-pi/2, 0, 0). (From the pose (0.6, 0.4, 0.3) above the horizontal the
/// falling finger whips its light distal phalanx through about 1.8 rad in 0.01 s at
/// t = 0.13 s, which a step of 0.01 s cannot resolve: Newton fails at step 13.)
const U0: [f64; 3] = [-std::f64::consts::FRAC_PI_2 + 0.4, 0.3, 0.2];

fn continuous_energy(system: &MultibodySystem, u: &[f64], v: &[f64]) -> f64 {
    let node = NodalKinematics::new(system, u);
    let v = DVector::from_column_slice(v);
    0.5 * v.dot(&(system.reduced_mass(&node) * &v)) + system.potential(node.q.as_slice())
}

fn energy_scale(system: &MultibodySystem) -> (f64, f64) {
    let e0 = system.potential(&system.configuration_of(&U0));
    let v_min =
        system.potential(&system.configuration_of(&[-std::f64::consts::FRAC_PI_2, 0.0, 0.0]));
    (e0, e0 - v_min)
}

/// Largest relative energy error of explicit Euler over `steps` steps.
fn explicit_euler_error(system: &MultibodySystem, steps: usize) -> f64 {
    let (e0, scale) = energy_scale(system);
    let (mut u, mut v) = (U0.to_vec(), vec![0.0; 3]);
    let mut worst = 0.0f64;
    for _ in 0..steps {
        let a = system.acceleration(&u, &v, &[0.0; 3]);
        for i in 0..3 {
            u[i] += DT * v[i];
            v[i] += DT * a[i];
        }
        let e = continuous_energy(system, &u, &v);
        worst = worst.max(((e - e0) / scale).abs());
        if !worst.is_finite() {
            return f64::INFINITY;
        }
    }
    worst
}

#[test]
fn midpoint_energy_error_is_bounded_without_drift_and_euler_drifts() {
    let system = finger_with_gravity(gravity(true));
    let (e0, scale) = energy_scale(&system);
    let steps = 100_000;
    let start = Instant::now();
    let traj = simulate(
        &system,
        DT,
        &U0,
        &[0.0; 3],
        &vec![vec![0.0; 3]; steps],
        &NewtonSettings::default(),
    )
    .expect("the unforced finger simulates");
    let errors: Vec<f64> = traj
        .u
        .iter()
        .zip(&traj.momentum)
        .map(|(u, pi)| (system.discrete_energy(u, pi) - e0) / scale)
        .collect();
    let elapsed = start.elapsed().as_secs_f64();
    let max_err = errors.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let tenth = errors.len() / 10;
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let (first, last) = (
        mean(&errors[..tenth]),
        mean(&errors[errors.len() - tenth..]),
    );
    let drift = (last - first).abs();
    let euler_steps = 2_000;
    let euler = explicit_euler_error(&system, euler_steps);
    let euler_short: Vec<(usize, f64)> = [10, 20, 50, 100]
        .iter()
        .map(|&n| (n, explicit_euler_error(&system, n)))
        .collect();
    let variational_short = errors[..=euler_steps]
        .iter()
        .fold(0.0f64, |a, b| a.max(b.abs()));
    println!(
        "E_0 = {e0:.6e} J, scale E_0 - V_min = {scale:.6e} J, {steps} steps of dt = {DT} in {elapsed:.1} s"
    );
    println!(
        "midpoint: max |E_n - E_0|/scale = {max_err:.3e}, mean first 10% = {first:.3e}, \
         mean last 10% = {last:.3e}, drift = {drift:.3e}"
    );
    println!(
        "over {euler_steps} steps: explicit Euler max error {euler:.3e}, midpoint {variational_short:.3e}, \
         ratio {:.1e}; explicit Euler (steps, error): {euler_short:.3?}",
        euler / variational_short
    );
    assert!(max_err < MAX_ERR, "energy error {max_err:e}");
    assert!(drift < MAX_DRIFT, "energy drift {drift:e}");
    assert!(
        euler > 10.0 * variational_short,
        "explicit Euler {euler:e} vs midpoint {variational_short:e}"
    );
}

/// Bound on max_n |E_n - E_0| / (E_0 - V_min): about 2.6 times the measured 7.7e-3.
const MAX_ERR: f64 = 2e-2;
/// Bound on |mean over the last 10% - mean over the first 10%| of the same relative
/// error: the measured 4.6e-5 is 0.6% of the error's amplitude; 2e-4 still shows any
/// drift of more than 2.5% of that amplitude over 1000 s.
const MAX_DRIFT: f64 = 2e-4;
