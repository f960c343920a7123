//! Time reversibility of the midpoint variational integrator.
//!
//! The midpoint discrete Lagrangian is symmetric, L_d(a, b) = L_d(b, a): its kinetic
//! term depends on (b - a) quadratically and its potential on (a + b)/2 (the joint springs
//! enter the same way). Hence D2 L_d(a, b) = D1 L_d(b, a), and the reversed sequence
//! q'_k = q_{N-k} satisfies the forced reduced DEL
//! P^T [D2 L_d(q'_{k-1}, q'_k) + D1 L_d(q'_k, q'_{k+1})] + dt/2 (tau'_{k-1} + tau'_k) = 0
//! with the torques in reversed order, tau'_k = tau_{N-1-k} (torques as functions of time
//! are even under time reversal; they are not negated). Its initial momentum is the left
//! Legendre transform pi'_0 = -P_N^T D1 L_d(q_N, q_{N-1}) - dt/2 tau_{N-1}
//! = -[P_N^T D2 L_d(q_{N-1}, q_N) + dt/2 tau_{N-1}] = -pi_N, the negated right momentum
//! at the end. So simulating back from (u_N, -pi_N) with reversed torques retraces the
//! forward motion node by node (and its momenta are the negated forward ones), up to
//! rounding and the Newton tolerance. Dampers are excluded: they are odd under time
//! reversal.
mod mechanics_support;

use dmocc::mechanics::{simulate, MultibodySystem, NewtonSettings, SimulationError};
use mechanics_support::*;

/// Forward and back; returns (max_n |u_n - u_0|, |u'_N - u_0|, max node error, relative
/// momentum error).
fn round_trip(
    name: &str,
    system: &MultibodySystem,
    u0: &[f64],
    amplitude: f64,
    steps: usize,
) -> (f64, f64, f64, f64) {
    let dt = 0.01;
    let d = system.dofs();
    let mut rng = rng(61);
    let torques: Vec<Vec<f64>> = (0..steps)
        .map(|_| uniform(&mut rng, d, amplitude))
        .collect();
    let settings = NewtonSettings::default();
    let forward = simulate(system, dt, u0, &vec![0.0; d], &torques, &settings)
        .unwrap_or_else(|e| panic!("{name}: forward simulation: {e}"));
    let reversed_torques: Vec<Vec<f64>> = torques.iter().rev().cloned().collect();
    let pi_end: Vec<f64> = forward.momentum[steps].iter().map(|p| -p).collect();
    let backward = simulate(
        system,
        dt,
        &forward.u[steps],
        &pi_end,
        &reversed_torques,
        &settings,
    )
    .unwrap_or_else(|e| panic!("{name}: backward simulation: {e}"));
    let back_to_start = amax(
        &backward.u[steps]
            .iter()
            .zip(u0)
            .map(|(a, b)| a - b)
            .collect::<Vec<_>>(),
    );
    let (mut node_err, mut momentum_err, mut momentum_scale) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..=steps {
        let (a, b) = (&backward.u[k], &forward.u[steps - k]);
        node_err = node_err.max(amax(
            &a.iter().zip(b).map(|(a, b)| a - b).collect::<Vec<_>>(),
        ));
        let (pa, pb) = (&backward.momentum[k], &forward.momentum[steps - k]);
        momentum_err = momentum_err.max(amax(
            &pa.iter().zip(pb).map(|(a, b)| a + b).collect::<Vec<_>>(),
        ));
        momentum_scale = momentum_scale.max(amax(pb));
    }
    let motion = forward
        .u
        .iter()
        .map(|u| amax(&u.iter().zip(u0).map(|(a, b)| a - b).collect::<Vec<_>>()))
        .fold(0.0, f64::max);
    println!(
        "{name}: {steps} steps, max_n |u_n - u_0| = {motion:.2}; back at start to {back_to_start:.2e}, \
         max node error {node_err:.2e}, max |pi'_k + pi_(N-k)| / max|pi| = {:.2e}",
        momentum_err / momentum_scale
    );
    (
        motion,
        back_to_start,
        node_err,
        momentum_err / momentum_scale,
    )
}

fn check(name: &str, figures: (f64, f64, f64, f64)) {
    let (motion, back_to_start, node_err, momentum_err) = figures;
    assert!(motion > 0.1, "{name}: the system barely moves");
    assert!(back_to_start < 1e-10, "{name}: {back_to_start:e}");
    assert!(node_err < 1e-10, "{name}: {node_err:e}");
    assert!(momentum_err < 1e-9, "{name}: momenta {momentum_err:e}");
}

#[test]
fn reversed_motion_retraces_the_forward_one() {
    let finger = with_springs(finger_with_gravity(gravity(true)), false);
    let name = "finger + springs";
    check(
        name,
        round_trip(name, &finger, &[-1.2, 0.3, 0.2], 2e-5, 500),
    );
    let tree = with_springs(two_branch_tree(gravity(true)), false);
    let name = "two-branch tree + springs";
    let u0 = [0.2, -0.1, 0.3, -1.3, 0.2, -0.2];
    check(name, round_trip(name, &tree, &u0, 1e-5, 300));
    // Control: dampers are odd under time reversal, so the round trip misses.
    let damped = with_springs(finger_with_gravity(gravity(true)), true);
    let (_, miss, _, _) = round_trip("finger + dampers", &damped, &[-1.2, 0.3, 0.2], 2e-5, 500);
    assert!(miss > 1e-4, "dampers should break reversibility: {miss:e}");
}

#[test]
fn newton_failure_names_the_step() {
    let finger = finger_with_gravity(gravity(true));
    let one = NewtonSettings {
        max_iterations: 1,
        ..NewtonSettings::default()
    };
    let err = simulate(
        &finger,
        0.01,
        &[0.6, 0.4, 0.3],
        &[0.0; 3],
        &vec![vec![0.0; 3]; 5],
        &one,
    )
    .expect_err("one Newton iteration cannot converge from rest under gravity");
    println!("max_iterations = 1: {err}");
    match err {
        SimulationError::NoConvergence {
            step, iterations, ..
        } => {
            assert_eq!(step, 0);
            assert_eq!(iterations, 1);
        }
        other => panic!("expected NoConvergence, got {other:?}"),
    }
    assert!(err.to_string().contains("step 0"), "{err}");
    // A genuine failure later on: released from (0.6, 0.4, 0.3) above the horizontal the
    // finger whips its distal phalanx faster than a 0.01 s step can follow.
    let err = simulate(
        &finger,
        0.01,
        &[0.6, 0.4, 0.3],
        &[0.0; 3],
        &vec![vec![0.0; 3]; 50],
        &NewtonSettings::default(),
    )
    .expect_err("the whip is not resolved at dt = 0.01");
    println!("dt = 0.01 from (0.6, 0.4, 0.3): {err}");
    match err {
        SimulationError::NoConvergence { step, .. } => {
            assert!(step > 0);
            assert!(err.to_string().contains(&format!("step {step}")), "{err}");
        }
        other => panic!("expected NoConvergence, got {other:?}"),
    }
    // Inputs of the wrong size are refused.
    assert!(matches!(
        simulate(&finger, 0.01, &[0.0; 2], &[0.0; 3], &[], &one),
        Err(SimulationError::Dimension(_))
    ));
}
