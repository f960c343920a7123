//! Helper systems and utilities shared by the `tests/mechanics_*.rs` files.
//!
//! Every helper system is built from the public API only (shapes, bodies, joints,
//! `MultibodySystem::new`, `JointSprings`), so that the tests also exercise the builder.
#![allow(dead_code)]

use dmocc::mechanics::models::index_finger;
use dmocc::mechanics::{Joint, JointKind, JointSprings, Matter, MultibodySystem, RigidBody, Shape};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A seeded generator: every test draws the same numbers on every run.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A vector of `n` numbers uniform in (-a, a).
pub fn uniform(rng: &mut ChaCha8Rng, n: usize, a: f64) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(-a..a)).collect()
}

fn cylinder(name: &str, length: f64, radius: f64) -> RigidBody {
    RigidBody::from_shape(
        name,
        Shape::Cylinder { length, radius },
        Matter::Density(1100.0),
    )
    .expect("a valid cylinder")
}

fn revolute(
    name: &str,
    axis: Vector3<f64>,
    parent: Option<usize>,
    child: usize,
    parent_point: Vector3<f64>,
) -> Joint {
    Joint {
        name: name.into(),
        kind: JointKind::Revolute { axis },
        parent,
        child,
        parent_point,
        child_point: Vector3::zeros(),
    }
}

/// Finger-sized gravity (-z), or none.
pub fn gravity(on: bool) -> Vector3<f64> {
    if on {
        Vector3::new(0.0, 0.0, -9.81)
    } else {
        Vector3::zeros()
    }
}

/// The canonical index finger with the given gravity vector.
pub fn finger_with_gravity(g: Vector3<f64>) -> MultibodySystem {
    let mut f = index_finger();
    f.gravity = g;
    f
}

/// A universal-joint chain: a universal joint at the base (first axis x fixed in the
/// world, second axis z fixed in the first body), then a revolute joint about x at the
/// first body's distal end, then a revolute joint about z (3 bodies, 4 dofs).
pub fn universal_chain(g: Vector3<f64>) -> MultibodySystem {
    let (l1, l2, l3) = (0.05, 0.03, 0.02);
    let bodies = vec![
        cylinder("b1", l1, 0.010),
        cylinder("b2", l2, 0.009),
        cylinder("b3", l3, 0.008),
    ];
    let joints = vec![
        Joint {
            name: "base".into(),
            kind: JointKind::Universal {
                first: Vector3::x(),
                second: Vector3::z(),
            },
            parent: None,
            child: 0,
            parent_point: Vector3::zeros(),
            child_point: Vector3::zeros(),
        },
        revolute("j2", Vector3::x(), Some(0), 1, Vector3::new(0.0, l1, 0.0)),
        revolute("j3", Vector3::z(), Some(1), 2, Vector3::new(0.0, l2, 0.0)),
    ];
    MultibodySystem::new(bodies, joints, g).expect("a valid chain")
}

/// A tree with two branches on a base body: the base body "palm" hangs on a revolute
/// joint (x) at the world origin; branch A (two bodies, revolute x then universal x/z)
/// starts at the palm's distal end, branch B (two bodies, revolute about z, then revolute
/// about an oblique axis) at a side point of the palm. Bodies and joints are listed out of
/// topological order on purpose (5 bodies, 6 dofs).
pub fn two_branch_tree(g: Vector3<f64>) -> MultibodySystem {
    let lp = 0.06;
    // Body indices: 0 a2, 1 palm, 2 b1, 3 a1, 4 b2.
    let bodies = vec![
        cylinder("a2", 0.025, 0.008),
        cylinder("palm", lp, 0.015),
        cylinder("b1", 0.03, 0.009),
        cylinder("a1", 0.04, 0.010),
        cylinder("b2", 0.02, 0.007),
    ];
    let joints = vec![
        Joint {
            name: "a_dist".into(),
            kind: JointKind::Universal {
                first: Vector3::x(),
                second: Vector3::z(),
            },
            parent: Some(3),
            child: 0,
            parent_point: Vector3::new(0.0, 0.04, 0.0),
            child_point: Vector3::zeros(),
        },
        revolute(
            "b_prox",
            Vector3::z(),
            Some(1),
            2,
            Vector3::new(0.015, 0.5 * lp, 0.0),
        ),
        revolute("palm", Vector3::x(), None, 1, Vector3::zeros()),
        revolute(
            "b_dist",
            Vector3::new(1.0, 0.0, 1.0),
            Some(2),
            4,
            Vector3::new(0.0, 0.03, 0.0),
        ),
        revolute(
            "a_prox",
            Vector3::x(),
            Some(1),
            3,
            Vector3::new(0.0, lp, 0.0),
        ),
    ];
    MultibodySystem::new(bodies, joints, g).expect("a valid tree")
}

/// A chain with a spherical base joint (rotation-vector coordinates, 3 dofs) at the
/// point `base`, then a revolute joint about x (2 bodies, 4 dofs).
pub fn spherical_chain(g: Vector3<f64>, base: Vector3<f64>) -> MultibodySystem {
    let l1 = 0.05;
    let bodies = vec![cylinder("s1", l1, 0.010), cylinder("s2", 0.03, 0.009)];
    let joints = vec![
        Joint {
            name: "ball".into(),
            kind: JointKind::Spherical,
            parent: None,
            child: 0,
            parent_point: base,
            child_point: Vector3::zeros(),
        },
        revolute("j2", Vector3::x(), Some(0), 1, Vector3::new(0.0, l1, 0.0)),
    ];
    MultibodySystem::new(bodies, joints, g).expect("a valid chain")
}

/// Springs and dampers of finger size on every dof of `system`.
pub fn with_springs(system: MultibodySystem, damping: bool) -> MultibodySystem {
    let d = system.dofs();
    let springs = JointSprings {
        stiffness: (0..d).map(|i| 2e-3 + 1e-3 * i as f64).collect(),
        damping: (0..d)
            .map(|i| if damping { 2e-5 + 1e-5 * i as f64 } else { 0.0 })
            .collect(),
        rest: (0..d).map(|i| 0.1 * (i as f64) - 0.15).collect(),
    };
    system.with_springs(springs).expect("valid springs")
}

/// Largest absolute entry of a slice.
pub fn amax(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, b| a.max(b.abs()))
}
