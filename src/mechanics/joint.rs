//! Joints: holonomic constraints between a body and its parent (or the fixed base).
//!
//! A joint connects a point of the parent (given in the parent's geometry frame, or in
//! the world frame for the base) with a point of the child (in the child's geometry frame).
//! At zero joint angles the child's geometry frame is parallel to the parent's.
use nalgebra::Vector3;

/// The kinds of joint and their degrees of freedom.
#[derive(Clone, Debug, PartialEq)]
pub enum JointKind {
    /// One rotation about `axis`, fixed in the parent (geometry frame); 5 constraints.
    Revolute {
        /// Unit axis in the parent's geometry frame (world frame for the base).
        axis: Vector3<f64>,
    },
    /// Rotation about `first` (fixed in the parent), then about `second` (fixed in the
    /// child, orthogonal to `first`): flexion plus abduction; 4 constraints.
    Universal {
        /// Unit first axis in the parent's geometry frame.
        first: Vector3<f64>,
        /// Unit second axis in the child's geometry frame.
        second: Vector3<f64>,
    },
    /// Any rotation about the joint point; 3 constraints.
    Spherical,
    /// The child is welded to the parent; 6 constraints.
    Fixed,
    /// No constraint at all: a free body (translation of the joint point in the parent's
    /// frame, then a rotation vector); 6 degrees of freedom, no joint constraint.
    Free,
}

impl JointKind {
    /// Degrees of freedom the joint leaves.
    pub fn dofs(&self) -> usize {
        match self {
            JointKind::Revolute { .. } => 1,
            JointKind::Universal { .. } => 2,
            JointKind::Spherical => 3,
            JointKind::Fixed => 0,
            JointKind::Free => 6,
        }
    }

    /// Number of constraints the joint adds to the six internal ones of the child.
    pub fn constraints(&self) -> usize {
        6 - self.dofs()
    }
}

/// A joint between `parent` (None: the fixed base) and `child`.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Name, unique within a system.
    pub name: String,
    /// What the joint allows.
    pub kind: JointKind,
    /// Index of the parent body, or None for the fixed base.
    pub parent: Option<usize>,
    /// Index of the child body.
    pub child: usize,
    /// Joint point on the parent (parent geometry frame; world frame for the base) \[m\].
    pub parent_point: Vector3<f64>,
    /// Joint point on the child (child geometry frame) \[m\].
    pub child_point: Vector3<f64>,
}
