//! The nodal reparametrisation q = F(u) against the holonomic constraints.
//!
//! The director formulation describes every body redundantly by q = (phi, d_1, d_2, d_3)
//! in R^12, tied together by the constraints g(q) = 0: orthonormal directors inside each
//! body and the joint conditions (coincident joint points, axis conditions). The nodal
//! reparametrisation F maps joint angles to directors so that g(F(u)) = 0 holds for every
//! u. Differentiating that identity gives G(F(u)) DF(u) = 0: DF(u) spans the tangent space
//! of the constraint manifold, i.e. it is a null space matrix. For revolute and universal
//! joints the columns of DF are exactly the twists of rotations about the (world) joint
//! axes through the joint points, which is how Betsch and Leyendecker's director-built
//! null space P(q) is made, so DF(u) = P(F(u)). For a spherical joint with rotation-vector
//! coordinates DF differs from P (its columns are twists about dexp(theta) axes, not about
//! e_x, e_y, e_z), but both span the same null space. Finally the joint angles read back
//! from the directors invert F for angles in (-pi, pi).
mod mechanics_support;

use dmocc::mechanics::models::index_finger;
use dmocc::mechanics::{MultibodySystem, NodalKinematics};
use mechanics_support::*;
use nalgebra::{DMatrix, Vector3};

const SAMPLES: usize = 200;

fn systems() -> Vec<(&'static str, MultibodySystem)> {
    vec![
        ("finger", index_finger()),
        ("universal chain", universal_chain(gravity(true))),
        ("two-branch tree", two_branch_tree(gravity(true))),
        (
            "spherical chain",
            spherical_chain(gravity(true), Vector3::new(0.01, -0.02, 0.03)),
        ),
    ]
}

fn singular_value_ratio(p: &DMatrix<f64>) -> f64 {
    let sv = p.clone().svd(false, false).singular_values;
    sv.min() / sv.max()
}

#[test]
fn reparametrisation_satisfies_the_constraints_and_spans_the_null_space() {
    for (name, system) in systems() {
        let mut rng = rng(11);
        let d = system.dofs();
        assert_eq!(
            system.coordinates() - system.constraint_count(),
            d,
            "{name}: n - m = d"
        );
        let (mut g_max, mut gp_max, mut gdf_max, mut p_df_max) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let mut rank_ratio = f64::INFINITY;
        for _ in 0..SAMPLES {
            let u = uniform(&mut rng, d, 3.0);
            let node = NodalKinematics::new(&system, &u);
            let q = node.q.as_slice();
            g_max = g_max.max(amax(&system.constraint_values(q)));
            let gq = system.constraint_jacobian(q);
            let p = system.null_space(q);
            gp_max = gp_max.max((&gq * &p).amax());
            gdf_max = gdf_max.max((&gq * &node.jacobian).amax());
            if no_spherical_joint(&system) {
                p_df_max = p_df_max.max((&p - &node.jacobian).amax());
            }
            rank_ratio = rank_ratio
                .min(singular_value_ratio(&p))
                .min(singular_value_ratio(&node.jacobian));
        }
        println!(
            "{name}: max |g(F(u))| = {g_max:.2e}, max |G P| = {gp_max:.2e}, max |G DF| = \
             {gdf_max:.2e}, max |P - DF| = {p_df_max:.2e}, min sigma_min/sigma_max = {rank_ratio:.2e}"
        );
        assert!(g_max < 1e-13, "{name}: g(F(u)) = {g_max:e}");
        assert!(gp_max < 1e-12, "{name}: G P = {gp_max:e}");
        assert!(gdf_max < 1e-12, "{name}: G DF = {gdf_max:e}");
        assert!(p_df_max < 1e-12, "{name}: P - DF = {p_df_max:e}");
        // Full column rank: no singular value below 1e-6 of the largest.
        assert!(rank_ratio > 1e-6, "{name}: rank ratio {rank_ratio:e}");
    }
}

#[test]
fn spherical_jacobian_and_director_null_space_span_the_same_space() {
    // P = DF A for an invertible A: the least-squares A reproduces P exactly.
    let system = spherical_chain(gravity(true), Vector3::new(0.01, -0.02, 0.03));
    let mut rng = rng(12);
    let mut worst = 0.0f64;
    for _ in 0..SAMPLES {
        let u = uniform(&mut rng, system.dofs(), 2.0);
        let node = NodalKinematics::new(&system, &u);
        let p = system.null_space(node.q.as_slice());
        let df = &node.jacobian;
        let a = (df.transpose() * df)
            .lu()
            .solve(&(df.transpose() * &p))
            .unwrap();
        worst = worst.max((df * a - &p).amax());
    }
    println!("spherical chain: max |DF A - P| = {worst:.2e}");
    assert!(worst < 1e-12, "{worst:e}");
}

#[test]
fn joint_angles_invert_the_reparametrisation() {
    for (name, system) in systems() {
        let mut rng = rng(13);
        let d = system.dofs();
        let mut worst = 0.0f64;
        for _ in 0..SAMPLES {
            // Revolute and universal angles anywhere in (-pi, pi); a rotation vector
            // with |theta| < pi.
            let u = if no_spherical_joint(&system) {
                uniform(&mut rng, d, std::f64::consts::PI * 0.999)
            } else {
                let mut u = uniform(&mut rng, d, 3.0);
                let theta = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
                if theta > 3.1 {
                    u[..3].iter_mut().for_each(|x| *x *= 3.1 / theta);
                }
                u
            };
            let back = system.joint_angles(&system.configuration_of(&u));
            let err = u
                .iter()
                .zip(&back)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            worst = worst.max(err);
        }
        println!("{name}: max |joint_angles(F(u)) - u| = {worst:.2e}");
        assert!(worst < 1e-12, "{name}: {worst:e}");
    }
}

/// Whether every joint is revolute, universal or fixed (so that DF(u) = P(F(u)) holds
/// column by column; a spherical joint's rotation vector gives another basis).
fn no_spherical_joint(system: &dmocc::mechanics::MultibodySystem) -> bool {
    system
        .joints()
        .iter()
        .all(|j| !matches!(j.kind, dmocc::mechanics::JointKind::Spherical))
}
