//! Exact derivatives of the mechanics against central finite differences.
//!
//! DMOCC hands Ipopt the reduced discrete Euler-Lagrange equations (DEL) and the forced
//! discrete Legendre transforms (left and right momenta) with their exact Jacobians and the
//! exact Hessian of the Lagrangian. All of them rest on q = F(u), DF(u), D^2F(u) and the
//! contracted third derivative D^3F[mu][y], computed by forward-mode automatic
//! differentiation with hyper-dual numbers. Here each level is checked against central
//! differences of the level below, for systems with revolute, universal and spherical
//! (rotation-vector) joints, with joint springs and dampers switched on (they add the
//! linear terms K u and C u to the reduced equations) and random u and tau:
//! - DF vs (F(u + h e_j) - F(u - h e_j)) / 2h, h = 1e-6;
//! - D^2F vs central second differences of F (h = 1e-4) and vs central differences of DF;
//! - D^3F[mu][y] vs central differences of D^2F[y] along mu;
//! - the local Jacobian blocks de/du_{n+z}, de/dtau_{n+z} of ReducedDynamics::evaluate vs
//!   central differences of its value;
//! - the blocks of the Hessian of mu . e (ReducedDynamics::hessian) vs central differences
//!   of mu^T de/du_{n+z}.
//!
//! Tolerance: the largest error of a derivative, divided by the largest entry of that
//! derivative (of all blocks of a term for the block tests), must stay below 1e-6.
mod mechanics_support;

use dmocc::mechanics::nodal::third_derivative_contracted;
use dmocc::mechanics::{
    MultibodySystem, Neighbourhood, NodalKinematics, ReducedDynamics, ReducedTerm,
};
use mechanics_support::*;
use nalgebra::{DMatrix, DVector, Vector3};
use std::collections::HashMap;

const TOL: f64 = 1e-6;
const H: f64 = 1e-6;
const SAMPLES: usize = 5;

fn systems() -> Vec<(&'static str, MultibodySystem)> {
    vec![
        (
            "finger + springs + dampers",
            with_springs(finger_with_gravity(gravity(true)), true),
        ),
        (
            "universal chain + springs",
            with_springs(universal_chain(gravity(true)), true),
        ),
        ("two-branch tree", two_branch_tree(gravity(true))),
        (
            "spherical chain + springs",
            with_springs(
                spherical_chain(Vector3::new(1.0, -2.0, -9.0), Vector3::new(0.01, 0.0, 0.02)),
                true,
            ),
        ),
    ]
}

fn shifted(u: &[f64], j: usize, h: f64) -> Vec<f64> {
    let mut v = u.to_vec();
    v[j] += h;
    v
}

fn relative(err: f64, scale: f64) -> f64 {
    err / scale.max(1e-300)
}

#[test]
fn nodal_kinematics_derivatives_match_finite_differences() {
    for (name, system) in systems() {
        let mut rng = rng(21);
        let d = system.dofs();
        let (mut e1, mut e2, mut e2b, mut e3) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for sample in 0..SAMPLES {
            // The first sample sits near u = 0 (series branch of the rotation vector).
            let u = uniform(&mut rng, d, if sample == 0 { 0.03 } else { 2.0 });
            let node = NodalKinematics::new(&system, &u);
            let f = |v: &[f64]| DVector::from_vec(system.configuration_of(v));
            // DF.
            let mut fd = DMatrix::zeros(system.coordinates(), d);
            for j in 0..d {
                fd.set_column(
                    j,
                    &((f(&shifted(&u, j, H)) - f(&shifted(&u, j, -H))) / (2.0 * H)),
                );
            }
            e1 = e1.max(relative(
                (&fd - &node.jacobian).amax(),
                node.jacobian.amax(),
            ));
            // D^2F by second differences of F and by first differences of DF.
            let h2 = 1e-4;
            let mut fd2 = DMatrix::zeros(system.coordinates(), d * d);
            let mut fd2b = DMatrix::zeros(system.coordinates(), d * d);
            for j in 0..d {
                let jp = NodalKinematics::new(&system, &shifted(&u, j, H)).jacobian;
                let jm = NodalKinematics::new(&system, &shifted(&u, j, -H)).jacobian;
                let dj = (jp - jm) / (2.0 * H);
                for k in 0..d {
                    let pp = shifted(&shifted(&u, j, h2), k, h2);
                    let pm = shifted(&shifted(&u, j, h2), k, -h2);
                    let mp = shifted(&shifted(&u, j, -h2), k, h2);
                    let mm = shifted(&shifted(&u, j, -h2), k, -h2);
                    fd2.set_column(
                        j * d + k,
                        &((f(&pp) - f(&pm) - f(&mp) + f(&mm)) / (4.0 * h2 * h2)),
                    );
                    fd2b.set_column(j * d + k, &dj.column(k));
                }
            }
            let scale = node.hessian().amax();
            e2 = e2.max(relative((&fd2 - node.hessian()).amax(), scale));
            e2b = e2b.max(relative((&fd2b - node.hessian()).amax(), scale));
            // D^3F[mu][y] vs d/dt D^2F(u + t mu)[y].
            let mu = DVector::from_vec(uniform(&mut rng, d, 1.0));
            let y = DVector::from_vec(uniform(&mut rng, system.coordinates(), 1.0));
            let third = third_derivative_contracted(&system, &u, &mu, &y);
            let along =
                |t: f64| -> Vec<f64> { u.iter().zip(mu.iter()).map(|(a, m)| a + t * m).collect() };
            let fd3 = (NodalKinematics::new(&system, &along(H)).hessian_contracted(&y)
                - NodalKinematics::new(&system, &along(-H)).hessian_contracted(&y))
                / (2.0 * H);
            e3 = e3.max(relative((&fd3 - &third).amax(), third.amax()));
        }
        println!(
            "{name}: relative errors DF {e1:.1e}, D2F (2nd diff of F) {e2:.1e}, \
             D2F (diff of DF) {e2b:.1e}, D3F[mu][y] {e3:.1e}"
        );
        for (what, e) in [("DF", e1), ("D2F", e2), ("D2F via DF", e2b), ("D3F", e3)] {
            assert!(e < TOL, "{name}: {what} relative error {e:e}");
        }
    }
}

/// A node triple n-1, n, n+1 and the intervals n-1, n.
struct Local {
    u: [Vec<f64>; 3],
    tau: [Vec<f64>; 2],
}

impl Local {
    fn nodes(&self, system: &MultibodySystem) -> [NodalKinematics; 3] {
        [0, 1, 2].map(|i| NodalKinematics::new(system, &self.u[i]))
    }

    fn with_u(&self, z: isize, j: usize, h: f64) -> Local {
        let mut u = self.u.clone();
        u[(z + 1) as usize][j] += h;
        Local {
            u,
            tau: self.tau.clone(),
        }
    }

    fn with_tau(&self, z: isize, j: usize, h: f64) -> Local {
        let mut tau = self.tau.clone();
        tau[(z + 1) as usize][j] += h;
        Local {
            u: self.u.clone(),
            tau,
        }
    }
}

fn evaluate(
    dynamics: &ReducedDynamics,
    system: &MultibodySystem,
    term: &ReducedTerm,
    local: &Local,
) -> dmocc::mechanics::TermDerivatives {
    let nodes = local.nodes(system);
    let at = Neighbourhood {
        nodes: [Some(&nodes[0]), Some(&nodes[1]), Some(&nodes[2])],
        u: [Some(&local.u[0]), Some(&local.u[1]), Some(&local.u[2])],
        tau: [Some(&local.tau[0]), Some(&local.tau[1])],
    };
    dynamics.evaluate(term, &at)
}

fn terms(dt: f64) -> Vec<(&'static str, ReducedTerm)> {
    vec![
        ("DEL", ReducedTerm::discrete_euler_lagrange(dt)),
        ("left momentum", ReducedTerm::left_momentum(dt)),
        ("right momentum", ReducedTerm::right_momentum(dt)),
    ]
}

fn random_local(rng: &mut rand_chacha::ChaCha8Rng, d: usize) -> Local {
    let centre = uniform(rng, d, 1.5);
    let u = [0, 1, 2].map(|_| {
        let step = uniform(rng, d, 0.2);
        centre
            .iter()
            .zip(&step)
            .map(|(a, b)| a + b)
            .collect::<Vec<f64>>()
    });
    Local {
        u,
        tau: [uniform(rng, d, 0.01), uniform(rng, d, 0.01)],
    }
}

#[test]
fn reduced_jacobian_blocks_match_finite_differences() {
    let dt = 0.02;
    for (name, system) in systems() {
        let dynamics = ReducedDynamics::new(&system);
        let d = system.dofs();
        let mut rng = rng(22);
        for (tname, term) in terms(dt) {
            let (mut worst_u, mut worst_tau) = (0.0f64, 0.0f64);
            for _ in 0..SAMPLES {
                let local = random_local(&mut rng, d);
                let exact = evaluate(&dynamics, &system, &term, &local);
                let scale = exact.du.iter().map(|(_, b)| b.amax()).fold(0.0, f64::max);
                let listed: Vec<isize> = exact.du.iter().map(|(z, _)| *z).collect();
                for z in -1..=1isize {
                    let mut fd = DMatrix::zeros(d, d);
                    for j in 0..d {
                        let vp = evaluate(&dynamics, &system, &term, &local.with_u(z, j, H)).value;
                        let vm = evaluate(&dynamics, &system, &term, &local.with_u(z, j, -H)).value;
                        fd.set_column(j, &((vp - vm) / (2.0 * H)));
                    }
                    let block = exact
                        .du
                        .iter()
                        .find(|(zz, _)| *zz == z)
                        .map(|(_, b)| b.clone())
                        .unwrap_or_else(|| DMatrix::zeros(d, d));
                    assert!(
                        listed.contains(&z) || fd.amax() == 0.0,
                        "{name} {tname}: missing block z = {z}"
                    );
                    worst_u = worst_u.max(relative((&fd - &block).amax(), scale));
                }
                // tau enters linearly: de/dtau_{n+z} = b_z I.
                for z in -1..=0isize {
                    let b = exact
                        .dtau
                        .iter()
                        .find(|(zz, _)| *zz == z)
                        .map_or(0.0, |(_, b)| *b);
                    for j in 0..d {
                        let vp =
                            evaluate(&dynamics, &system, &term, &local.with_tau(z, j, H)).value;
                        let vm =
                            evaluate(&dynamics, &system, &term, &local.with_tau(z, j, -H)).value;
                        let mut col = (vp - vm) / (2.0 * H);
                        col[j] -= b;
                        worst_tau = worst_tau.max(relative(col.amax(), dt / 2.0));
                    }
                }
            }
            println!(
                "{name}, {tname}: du blocks relative error {worst_u:.1e}, dtau {worst_tau:.1e}"
            );
            assert!(worst_u < TOL, "{name} {tname}: du {worst_u:e}");
            assert!(worst_tau < TOL, "{name} {tname}: dtau {worst_tau:e}");
        }
    }
}

#[test]
fn reduced_hessian_blocks_match_finite_differences() {
    let dt = 0.02;
    for (name, system) in systems() {
        let dynamics = ReducedDynamics::new(&system);
        let d = system.dofs();
        let mut rng = rng(23);
        for (tname, term) in terms(dt) {
            let mut worst = 0.0f64;
            for _ in 0..SAMPLES {
                let local = random_local(&mut rng, d);
                let mu = DVector::from_vec(uniform(&mut rng, d, 1.0));
                let nodes = local.nodes(&system);
                let at = Neighbourhood {
                    nodes: [Some(&nodes[0]), Some(&nodes[1]), Some(&nodes[2])],
                    u: [Some(&local.u[0]), Some(&local.u[1]), Some(&local.u[2])],
                    tau: [Some(&local.tau[0]), Some(&local.tau[1])],
                };
                let mut exact: HashMap<(isize, isize), DMatrix<f64>> = HashMap::new();
                for ((z1, z2), block) in dynamics.hessian(&system, &term, &at, &mu) {
                    assert!(z1 <= z2, "{name} {tname}: block ({z1}, {z2}) not upper");
                    exact.insert((z1, z2), block.clone());
                    exact.insert((z2, z1), block.transpose());
                }
                let scale = exact.values().map(|b| b.amax()).fold(0.0, f64::max);
                // Gradient of mu . e with respect to u_{n+z1}: (de/du_{n+z1})^T mu.
                let grad = |l: &Local, z1: isize| -> DVector<f64> {
                    evaluate(&dynamics, &system, &term, l)
                        .du
                        .iter()
                        .find(|(z, _)| *z == z1)
                        .map(|(_, b)| b.tr_mul(&mu))
                        .unwrap_or_else(|| DVector::zeros(d))
                };
                for z1 in -1..=1isize {
                    for z2 in -1..=1isize {
                        let mut fd = DMatrix::zeros(d, d);
                        for j in 0..d {
                            let col = (grad(&local.with_u(z2, j, H), z1)
                                - grad(&local.with_u(z2, j, -H), z1))
                                / (2.0 * H);
                            fd.set_column(j, &col);
                        }
                        let block = exact
                            .get(&(z1, z2))
                            .cloned()
                            .unwrap_or_else(|| DMatrix::zeros(d, d));
                        worst = worst.max(relative((&fd - &block).amax(), scale));
                    }
                }
            }
            println!("{name}, {tname}: Hessian blocks relative error {worst:.1e}");
            assert!(worst < TOL, "{name} {tname}: Hessian {worst:e}");
        }
    }
}
