//! Discrete Noether theorem: momentum maps of the midpoint variational integrator.
//!
//! If the discrete Lagrangian is invariant under a group action, the discrete flow keeps
//! the conjugate discrete momentum map exactly (up to rounding and the Newton tolerance),
//! and forcing changes it exactly by the forces' work on the symmetry direction.
//!
//! 1. Planar chain (the finger) without gravity: turning the whole chain about the base
//!    axis, u_0 -> u_0 + s, is a symmetry of L_d (M is invariant, V = 0), and the base
//!    column of P is exactly that rotation's twist. So the unforced interval momentum
//!    J_n = [P_{n+1}^T D2 L_d(q_n, q_{n+1})]_0 = -[P_n^T D1 L_d(q_n, q_{n+1})]_0 obeys,
//!    by the DEL at node n, J_n - J_{n-1} = dt/2 (tau_{n-1} + tau_n)_0. For the nodal
//!    (forced Legendre transform) momenta returned by `simulate`,
//!    pi_n = P_n^T D2 L_d(q_{n-1}, q_n) + dt/2 tau_{n-1}, the same identity reads
//!    pi_{n+1,0} - pi_{n,0} = dt tau_{n,0}. Torques on all joints are random; the torques
//!    of the other joints are internal and do not enter. With gravity on the identity
//!    fails (gravity breaks the symmetry), which the test also checks.
//! 2. Chain with a spherical base joint, no gravity, no torques: rotating the whole
//!    system about the base point is a symmetry of the midpoint L_d (kinetic term
//!    invariant because M acts alike on the three components of phi and of each
//!    director), so the discrete angular momentum about the base point,
//!    L = sum_k (phi_k - x_0) x p_phi_k + sum_I d_I^k x p_dI^k with the redundant
//!    momentum p = D2 L_d(q_{n-1}, q_n) = M (q_n - q_{n-1})/dt, is constant. It is the
//!    momentum map because <p, w x q> = w . L for the infinitesimal rotation
//!    xi_q = w x q about x_0, and xi_q is tangent to the constraint manifold (the base
//!    point is fixed), hence xi_q = P a for some a and <p, xi_q> = <P^T p, a> = <pi, a>:
//!    the reduced DEL, which equates the left and right pi at every node, thus carries
//!    w . L from one interval to the next. A spring and damper on the (internal) revolute
//!    joint do not touch the symmetry: a rotation of the whole system leaves the relative
//!    angle unchanged, so the symmetry direction a has no component on that joint.
mod mechanics_support;

use dmocc::mechanics::kinematics::body_vector;
use dmocc::mechanics::{
    simulate, JointSprings, MidpointLagrangian, MultibodySystem, NewtonSettings, NodalKinematics,
};
use mechanics_support::*;
use nalgebra::{DVector, Vector3};

const DT: f64 = 0.01;

/// Max over n of the two base-joint residuals, relative to the largest |pi_{n,0}|.
fn base_momentum_residuals(
    system: &MultibodySystem,
    u0: &[f64],
    steps: usize,
    seed: u64,
) -> (f64, f64, f64) {
    let mut rng = rng(seed);
    // Torques of finger size per joint (N m), uniform and independent per step.
    let amplitude = [1e-4, 2e-5, 1e-6];
    let torques: Vec<Vec<f64>> = (0..steps)
        .map(|_| {
            uniform(&mut rng, 3, 1.0)
                .iter()
                .zip(&amplitude)
                .map(|(r, a)| r * a)
                .collect()
        })
        .collect();
    let traj = simulate(
        system,
        DT,
        u0,
        &[0.0; 3],
        &torques,
        &NewtonSettings::default(),
    )
    .expect("the driven finger simulates");
    let scale = traj.momentum.iter().map(|p| p[0].abs()).fold(0.0, f64::max);
    let (mut nodal, mut interval) = (0.0f64, 0.0f64);
    for n in 0..steps {
        let r = traj.momentum[n + 1][0] - traj.momentum[n][0] - DT * torques[n][0];
        nodal = nodal.max(r.abs());
        if n >= 1 {
            // J_n = pi_{n+1} - dt/2 tau_n, J_{n-1} = pi_n - dt/2 tau_{n-1}.
            let jn = traj.momentum[n + 1][0] - 0.5 * DT * torques[n][0];
            let jm = traj.momentum[n][0] - 0.5 * DT * torques[n - 1][0];
            let r = jn - jm - 0.5 * DT * (torques[n - 1][0] + torques[n][0]);
            interval = interval.max(r.abs());
        }
    }
    (nodal / scale, interval / scale, scale)
}

#[test]
fn base_joint_momentum_changes_by_the_base_torque_impulse() {
    let steps = 10_000;
    let free = finger_with_gravity(Vector3::zeros());
    let (nodal, interval, scale) = base_momentum_residuals(&free, &[0.3, 0.5, 0.2], steps, 41);
    println!(
        "finger, gravity off, {steps} random-torque steps: max |pi_0| = {scale:.3e}; \
         max |pi_{{n+1,0}} - pi_{{n,0}} - dt tau_{{n,0}}| / max|pi_0| = {nodal:.2e}; \
         max |J_n - J_{{n-1}} - dt/2 (tau_{{n-1}} + tau_n)_0| / max|pi_0| = {interval:.2e}"
    );
    // Tolerance 1e-12 relative to max |pi_0| (about 1e-16 N m s absolute): the momenta
    // come from M (q_n - q_{n-1})/dt with a cancellation of about 1e3 (terms of 0.1
    // against momenta of 1e-4), so rounding alone gives about 1e-13 relative per step.
    // The nodal identity reached 8.9e-13 with P from products of joint factors and
    // 1.1e-12 with P from the world joint axes (mechanics::tree_derivatives): both
    // rounding, so its bound is 2e-12.
    assert!(nodal < 2e-12, "nodal residual {nodal:e}");
    assert!(interval < 2e-12, "interval residual {interval:e}");
    // Control: gravity breaks the symmetry and the identity fails visibly.
    let heavy = finger_with_gravity(gravity(true));
    let (nodal_g, _, _) = base_momentum_residuals(&heavy, &[-1.2, 0.3, 0.2], 100, 41);
    println!("finger, gravity on, 100 steps: relative residual {nodal_g:.2e}");
    assert!(
        nodal_g > 1e-3,
        "gravity should break the symmetry: {nodal_g:e}"
    );
}

/// Angular momentum about x0 of the interval (q_a, q_b): sum over the bodies'
/// centre-of-mass and director components of (x - x0) x p, p = D2 L_d(q_a, q_b).
fn angular_momentum(
    lagrangian: &MidpointLagrangian,
    bodies: usize,
    qa: &DVector<f64>,
    qb: &DVector<f64>,
    x0: &Vector3<f64>,
) -> Vector3<f64> {
    let p = lagrangian.d2(qa, qb);
    let (qb, p) = (qb.as_slice(), p.as_slice());
    let mut l = Vector3::zeros();
    for k in 0..bodies {
        l += (body_vector(qb, k, 0) - x0).cross(&body_vector(p, k, 0));
        for i in 1..4 {
            l += body_vector(qb, k, i).cross(&body_vector(p, k, i));
        }
    }
    l
}

#[test]
fn spherical_base_keeps_angular_momentum_about_the_base_point() {
    let x0 = Vector3::new(0.01, -0.02, 0.03);
    let system = spherical_chain(Vector3::zeros(), x0)
        .with_springs(JointSprings {
            stiffness: vec![0.0, 0.0, 0.0, 0.002],
            damping: vec![0.0, 0.0, 0.0, 1e-7],
            rest: vec![0.0, 0.0, 0.0, 0.3],
        })
        .expect("valid springs");
    let mut rng = rng(42);
    let u0 = uniform(&mut rng, 4, 1.0);
    let mut rates = DVector::from_vec(uniform(&mut rng, 4, 3.0));
    rates[3] = 10.0;
    let pi0 = system.reduced_mass(&NodalKinematics::new(&system, &u0)) * rates;
    let steps = 10_000;
    let traj = simulate(
        &system,
        DT,
        &u0,
        pi0.as_slice(),
        &vec![vec![0.0; 4]; steps],
        &NewtonSettings::default(),
    )
    .expect("the free spherical chain simulates");
    let lagrangian = MidpointLagrangian::new(&system, DT);
    let q: Vec<DVector<f64>> = traj
        .u
        .iter()
        .map(|u| DVector::from_vec(system.configuration_of(u)))
        .collect();
    let bodies = system.bodies().len();
    let l0 = angular_momentum(&lagrangian, bodies, &q[0], &q[1], &x0);
    let drift = q
        .windows(2)
        .map(|w| (angular_momentum(&lagrangian, bodies, &w[0], &w[1], &x0) - l0).norm())
        .fold(0.0, f64::max)
        / l0.norm();
    // The relative joint does move (so the test is not trivially about a rigid spin).
    let swing = traj
        .u
        .iter()
        .map(|u| u[3])
        .fold(f64::NEG_INFINITY, f64::max)
        - traj.u.iter().map(|u| u[3]).fold(f64::INFINITY, f64::min);
    println!(
        "spherical chain, gravity off, {steps} steps: |L_0| = {:.3e}, max |L_n - L_0|/|L_0| = \
         {drift:.2e}, range of the revolute angle {swing:.2} rad",
        l0.norm()
    );
    assert!(swing > 0.1, "the revolute joint barely moves: {swing}");
    assert!(drift < 1e-11, "angular momentum drift {drift:e}");
    // Control: the angular momentum about another point changes (the centre of mass
    // moves), so the check is sensitive.
    let off = x0 + Vector3::new(0.05, 0.0, 0.0);
    let l_off0 = angular_momentum(&lagrangian, bodies, &q[0], &q[1], &off);
    let off_drift = q
        .windows(2)
        .map(|w| (angular_momentum(&lagrangian, bodies, &w[0], &w[1], &off) - l_off0).norm())
        .fold(0.0, f64::max)
        / l_off0.norm();
    println!("about a point off the base: max relative change {off_drift:.2e}");
    assert!(off_drift > 1e-3);
}
