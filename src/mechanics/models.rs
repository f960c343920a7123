//! Ready-made systems: the canonical index finger of `docs/index_finger.md`
//! and small classics used in tests and examples.
use super::body::RigidBody;
use super::joint::{Joint, JointKind};
use super::shape::{Matter, Shape};
use super::system::MultibodySystem;
use nalgebra::Vector3;

/// Lengths of the proximal, medial and distal phalanges \[m\]: Buchholz et al. (1992)
/// ratios 0.245 / 0.143 / 0.097 of a 0.19 m hand.
pub const FINGER_LENGTHS: [f64; 3] = [0.0466, 0.0272, 0.0184];
/// Radii of the phalanges \[m\] (this project's choice).
pub const FINGER_RADII: [f64; 3] = [0.0100, 0.0090, 0.0080];
/// Density of the phalanges \[kg/m^3\] (this project's choice).
pub const FINGER_DENSITY: f64 = 1100.0;
/// Standard gravity \[m/s^2\].
pub const STANDARD_GRAVITY: f64 = 9.81;

/// A planar serial chain of bodies joined by revolute joints about the world (and
/// body-fixed) x axis, the first joint at the origin; each body extends along its e_2 from
/// its proximal joint, and the next joint sits at its distal end.
pub fn planar_chain(
    names: &[&str],
    joint_names: &[&str],
    shapes: &[Shape],
    matter: Matter,
    gravity: Vector3<f64>,
) -> MultibodySystem {
    let mut bodies = Vec::new();
    let mut joints = Vec::new();
    for (k, shape) in shapes.iter().enumerate() {
        bodies.push(RigidBody::from_shape(names[k], shape.clone(), matter).expect("valid shape"));
        joints.push(Joint {
            name: joint_names[k].to_string(),
            kind: JointKind::Revolute { axis: Vector3::x() },
            parent: if k == 0 { None } else { Some(k - 1) },
            child: k,
            parent_point: if k == 0 {
                Vector3::zeros()
            } else {
                shapes[k - 1].distal_end()
            },
            child_point: Vector3::zeros(),
        });
    }
    MultibodySystem::new(bodies, joints, gravity).expect("a chain is a tree")
}

/// The canonical index finger (docs/index_finger.md section 1): proximal and medial phalanges as solid
/// cylinders, the distal one a solid cone with its base at the DIP joint, revolute MCP,
/// PIP and DIP joints about x, gravity 9.81 m/s^2 along -z.
pub fn index_finger() -> MultibodySystem {
    let [l1, l2, l3] = FINGER_LENGTHS;
    let [r1, r2, r3] = FINGER_RADII;
    planar_chain(
        &["proximal", "medial", "distal"],
        &["mcp", "pip", "dip"],
        &[
            Shape::Cylinder {
                length: l1,
                radius: r1,
            },
            Shape::Cylinder {
                length: l2,
                radius: r2,
            },
            Shape::Cone {
                length: l3,
                radius: r3,
                apex_first: false,
            },
        ],
        Matter::Density(FINGER_DENSITY),
        Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
    )
}

/// The fingertip (the cone's apex) in the distal phalanx's geometry frame.
pub fn fingertip() -> (usize, Vector3<f64>) {
    (2, Vector3::new(0.0, FINGER_LENGTHS[2], 0.0))
}
