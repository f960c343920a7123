//! The world-axis derivatives of q = F(u) (revolute, universal and fixed trees) against
//! the hyper-dual automatic differentiation of F, on a branched tree with a universal
//! joint and bodies out of topological order, and on a universal-joint chain: q, DF,
//! D^2F, every contraction the transcription uses, the mass products P_a^T M P_b and
//! D(P_a mu)^T M P_b between two different nodes, and D^3F\[mu\]\[y\].
mod mechanics_support;

use dmocc::mechanics::nodal::{third_derivative_contracted, third_derivative_contracted_dual};
use dmocc::mechanics::{MultibodySystem, NodalKinematics};
use mechanics_support::{gravity, rng, two_branch_tree, uniform, universal_chain};
use nalgebra::{DMatrix, DVector};

fn dense_product(a: &DMatrix<f64>, b: &DMatrix<f64>, m: &DVector<f64>) -> DMatrix<f64> {
    let mut ma = a.clone();
    for (mut row, &w) in ma.row_iter_mut().zip(m.iter()) {
        row *= w;
    }
    ma.tr_mul(b)
}

fn close(name: &str, a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    let scale = b.amax().max(1e-300);
    let err = (a - b).amax() / scale;
    assert!(err < 1e-12, "{name}: relative error {err:e}\n{a}\n{b}");
    err
}

fn check(system: &MultibodySystem, seed: u64) -> f64 {
    let (n, d) = (system.coordinates(), system.dofs());
    let mass = DVector::from_vec(system.mass_diagonal());
    let mut r = rng(seed);
    let mut worst: f64 = 0.0;
    for _ in 0..5 {
        let ua = uniform(&mut r, d, 1.5);
        let ub = uniform(&mut r, d, 1.5);
        let mu = DVector::from_vec(uniform(&mut r, d, 1.0));
        let y = DVector::from_vec(uniform(&mut r, n, 1.0));
        let (ta, tb) = (
            NodalKinematics::new(system, &ua),
            NodalKinematics::new(system, &ub),
        );
        let (da, db) = (
            NodalKinematics::new_dual(system, &ua),
            NodalKinematics::new_dual(system, &ub),
        );
        assert!((&ta.q - &da.q).amax() < 1e-14);
        worst = worst.max(close("DF", &ta.jacobian, &da.jacobian));
        worst = worst.max(close("D2F", &ta.hessian(), &da.hessian()));
        worst = worst.max(close(
            "D2F[y]",
            &ta.hessian_contracted(&y),
            &da.hessian_contracted(&y),
        ));
        worst = worst.max(close(
            "D(P mu)",
            &ta.hessian_times(&mu),
            &da.hessian_times(&mu),
        ));
        worst = worst.max(close(
            "Pa^T M Pb",
            &ta.mass_product(&tb, &mass),
            &dense_product(&da.jacobian, &db.jacobian, &mass),
        ));
        worst = worst.max(close(
            "Pa^T M Pa",
            &ta.mass_product(&ta, &mass),
            &dense_product(&da.jacobian, &da.jacobian, &mass),
        ));
        worst = worst.max(close(
            "D(Pa mu)^T M Pb",
            &ta.hessian_times_mass_product(&mu, &tb, &mass),
            &dense_product(&da.hessian_times(&mu), &db.jacobian, &mass),
        ));
        worst = worst.max(close(
            "D(Pa mu)^T M Pa",
            &ta.hessian_times_mass_product(&mu, &ta, &mass),
            &dense_product(&da.hessian_times(&mu), &da.jacobian, &mass),
        ));
        worst = worst.max(close(
            "D3F[mu][y]",
            &third_derivative_contracted(system, &ua, &mu, &y),
            &third_derivative_contracted_dual(system, &ua, &mu, &y),
        ));
    }
    worst
}

#[test]
fn world_axis_derivatives_match_hyper_duals_on_a_branched_tree() {
    let worst = check(&two_branch_tree(gravity(true)), 11);
    println!("two-branch tree: worst relative difference {worst:e}");
}

#[test]
fn world_axis_derivatives_match_hyper_duals_on_a_universal_chain() {
    let worst = check(&universal_chain(gravity(true)), 12);
    println!("universal chain: worst relative difference {worst:e}");
}
