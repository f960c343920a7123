//! A tree of rigid bodies attached to a fixed base by joints.
use super::body::{RigidBody, BODY_COORDINATES};
use super::joint::{Joint, JointKind};
use super::tree_derivatives::DofTree;
use nalgebra::Vector3;
use std::sync::Arc;
use thiserror::Error;

/// Why a set of bodies and joints is not a valid tree system.
#[derive(Debug, Error, PartialEq)]
pub enum SystemError {
    /// A joint names a body index that does not exist.
    #[error("joint '{joint}' names body {index}, but the system has {count} bodies")]
    MissingBody {
        /// Joint name.
        joint: String,
        /// The index it names.
        index: usize,
        /// Number of bodies.
        count: usize,
    },
    /// A body is the child of no joint, or of several.
    #[error("body '{body}' is the child of {count} joints; every body needs exactly one")]
    ChildCount {
        /// Body name.
        body: String,
        /// How many joints name it as child.
        count: usize,
    },
    /// The joints form a cycle (or a body is its own ancestor).
    #[error("the joints form a cycle through body '{body}': a system must be a tree on the base")]
    Cycle {
        /// A body on the cycle.
        body: String,
    },
    /// An axis is zero, not finite, or universal axes are not orthogonal.
    #[error("joint '{joint}': {reason}")]
    BadAxis {
        /// Joint name.
        joint: String,
        /// What is wrong.
        reason: String,
    },
    /// Gravity or a joint point is not finite.
    #[error("{what} is not finite")]
    NotFinite {
        /// Which quantity.
        what: String,
    },
    /// Spring settings do not match the degrees of freedom, or are negative.
    #[error("joint springs: {0}")]
    Springs(String),
}

/// Linear visco-elastic joint forces in the generalised coordinates:
/// f = -K (u - u_rest) - C udot (diagonal K and C, one entry per degree of freedom).
#[derive(Clone, Debug, PartialEq)]
pub struct JointSprings {
    /// Stiffness K_i \[N m / rad\], one per degree of freedom.
    pub stiffness: Vec<f64>,
    /// Damping C_i \[N m s / rad\], one per degree of freedom.
    pub damping: Vec<f64>,
    /// Rest angles u_rest \[rad\].
    pub rest: Vec<f64>,
}

/// Which pairs of joint coordinates (i, j) the reduced equations couple, from the tree
/// alone, in O(1) per pair and O(number of coordinates) memory.
///
/// Body b's configuration q_b = F_b(u) depends only on the coordinates of the joints on
/// its path to the base, and the reduced equations of coordinate i, P_i(q)^T r(q), sum
/// over the bodies moved by its joint. So every derivative d(row i)/du_j, every second
/// derivative of a body's quantities d^2/du_i du_j, and so the reduced Jacobian and
/// Hessian of the dynamics, vanish identically unless i and j lie on one root path
/// ([`Self::on_one_root_path`]): for a tree of branches (a hand's fingers) this removes
/// the couplings between branches. The reduced mass matrix P^T M P, and so its inverse,
/// is block diagonal over the components below the base's joints
/// ([`Self::same_component`]).
#[derive(Clone, Debug)]
pub struct CoordinateCoupling {
    /// The joint of each coordinate.
    joint: Vec<usize>,
    /// Depth-first entry count of each joint.
    enter: Vec<usize>,
    /// Depth-first exit count of each joint.
    leave: Vec<usize>,
    /// The joint on the base above each joint.
    root: Vec<usize>,
}

impl CoordinateCoupling {
    /// Whether the joint of coordinate i is that of j, one of its ancestors or one of
    /// its descendants.
    pub fn on_one_root_path(&self, i: usize, j: usize) -> bool {
        let (a, b) = (self.joint[i], self.joint[j]);
        let below =
            |a: usize, b: usize| self.enter[a] <= self.enter[b] && self.leave[b] <= self.leave[a];
        below(a, b) || below(b, a)
    }

    /// Whether coordinates i and j lie below one joint on the base.
    pub fn same_component(&self, i: usize, j: usize) -> bool {
        self.root[self.joint[i]] == self.root[self.joint[j]]
    }
}

/// A multibody system: bodies, joints forming a tree on the fixed base, uniform gravity,
/// optional joint springs.
#[derive(Clone, Debug)]
pub struct MultibodySystem {
    bodies: Vec<RigidBody>,
    joints: Vec<Joint>,
    /// Gravitational acceleration vector in the world frame \[m/s^2\].
    pub gravity: Vector3<f64>,
    springs: Option<JointSprings>,
    /// Joint indices, parents before children.
    order: Vec<usize>,
    /// Offset of each joint's angles in u.
    dof_offset: Vec<usize>,
    /// For each joint, the bodies moved by it (its child and the child's descendants).
    subtree: Vec<Vec<usize>>,
    /// Index of the joint whose child each body is.
    joint_of_body: Vec<usize>,
    /// The tree of degrees of freedom (None with spherical or free joints).
    dof_tree: Option<Arc<DofTree>>,
}

impl MultibodySystem {
    /// Builds and checks a system: every body the child of exactly one joint, no cycles,
    /// unit axes (normalised here), orthogonal universal axes, finite data.
    pub fn new(
        bodies: Vec<RigidBody>,
        mut joints: Vec<Joint>,
        gravity: Vector3<f64>,
    ) -> Result<Self, SystemError> {
        let nb = bodies.len();
        if !gravity.iter().all(|g| g.is_finite()) {
            return Err(SystemError::NotFinite {
                what: "gravity".into(),
            });
        }
        let mut joint_of_body = vec![usize::MAX; nb];
        let mut child_count = vec![0usize; nb];
        for (j, joint) in joints.iter_mut().enumerate() {
            for index in joint.parent.iter().chain(std::iter::once(&joint.child)) {
                if *index >= nb {
                    return Err(SystemError::MissingBody {
                        joint: joint.name.clone(),
                        index: *index,
                        count: nb,
                    });
                }
            }
            if !joint
                .parent_point
                .iter()
                .chain(joint.child_point.iter())
                .all(|v| v.is_finite())
            {
                return Err(SystemError::NotFinite {
                    what: format!("joint '{}' point", joint.name),
                });
            }
            normalise_axes(joint)?;
            child_count[joint.child] += 1;
            joint_of_body[joint.child] = j;
        }
        for (k, &count) in child_count.iter().enumerate() {
            if count != 1 {
                return Err(SystemError::ChildCount {
                    body: bodies[k].name.clone(),
                    count,
                });
            }
        }
        // Topological order: a joint after the joint of its parent body.
        let mut depth = vec![usize::MAX; joints.len()];
        // on_chain[i] == j marks the joints met on j's walk to the base (O(depth) per joint).
        let mut on_chain = vec![usize::MAX; joints.len()];
        for (j, depth_j) in depth.iter_mut().enumerate() {
            let mut chain = vec![j];
            on_chain[j] = j;
            let mut current = j;
            while let Some(p) = joints[current].parent {
                current = joint_of_body[p];
                if on_chain[current] == j || chain.len() > joints.len() {
                    return Err(SystemError::Cycle {
                        body: bodies[p].name.clone(),
                    });
                }
                chain.push(current);
                on_chain[current] = j;
            }
            *depth_j = chain.len();
        }
        let mut order: Vec<usize> = (0..joints.len()).collect();
        order.sort_by_key(|&j| (depth[j], j));
        let mut dof_offset = Vec::with_capacity(joints.len());
        let mut offset = 0;
        for joint in &joints {
            dof_offset.push(offset);
            offset += joint.kind.dofs();
        }
        // Body k belongs to the subtree of every joint on its path to the base (bodies in
        // increasing order in every list; O(bodies x depth)).
        let mut subtree = vec![Vec::new(); joints.len()];
        for (k, &jk) in joint_of_body.iter().enumerate() {
            let mut current = jk;
            loop {
                subtree[current].push(k);
                match joints[current].parent {
                    Some(p) => current = joint_of_body[p],
                    None => break,
                }
            }
        }
        let mut system = MultibodySystem {
            bodies,
            joints,
            gravity,
            springs: None,
            order,
            dof_offset,
            subtree,
            joint_of_body,
            dof_tree: None,
        };
        system.dof_tree = DofTree::new(&system).map(Arc::new);
        Ok(system)
    }

    /// Adds linear joint springs and dampers (one entry per degree of freedom).
    pub fn with_springs(mut self, springs: JointSprings) -> Result<Self, SystemError> {
        let d = self.dofs();
        for (name, v) in [
            ("stiffness", &springs.stiffness),
            ("damping", &springs.damping),
            ("rest", &springs.rest),
        ] {
            if v.len() != d {
                return Err(SystemError::Springs(format!(
                    "{name} has {} entries, the system has {d} degrees of freedom",
                    v.len()
                )));
            }
            if !v.iter().all(|x| x.is_finite()) {
                return Err(SystemError::Springs(format!("{name} is not finite")));
            }
        }
        if springs
            .stiffness
            .iter()
            .chain(&springs.damping)
            .any(|&x| x < 0.0)
        {
            return Err(SystemError::Springs(
                "stiffness and damping must be >= 0".into(),
            ));
        }
        self.springs = Some(springs);
        Ok(self)
    }

    /// The bodies, in their given order (body k owns q\[12k..12k+12\]).
    pub fn bodies(&self) -> &[RigidBody] {
        &self.bodies
    }

    /// The joints, in their given order (their angles follow this order in u).
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Joint springs, if any.
    pub fn springs(&self) -> Option<&JointSprings> {
        self.springs.as_ref()
    }

    /// Joint indices with parents before children.
    pub fn topological_order(&self) -> &[usize] {
        &self.order
    }

    /// Offset of joint `j`'s angles in the generalised coordinates u.
    pub fn dof_offset(&self, j: usize) -> usize {
        self.dof_offset[j]
    }

    /// Bodies moved by joint `j`: its child and all the child's descendants.
    pub fn subtree(&self, j: usize) -> &[usize] {
        &self.subtree[j]
    }

    /// Which pairs of joint coordinates lie on one path from the base, or in one
    /// component of the tree (see [`CoordinateCoupling`]). O(number of coordinates).
    pub fn coordinate_coupling(&self) -> CoordinateCoupling {
        let n = self.joints.len();
        let parent_joint = |j: usize| self.joints[j].parent.map(|b| self.joint_of_body[b]);
        let mut children = vec![Vec::new(); n];
        let mut roots = Vec::new();
        for &j in &self.order {
            match parent_joint(j) {
                Some(p) => children[p].push(j),
                None => roots.push(j),
            }
        }
        // Depth-first entry and exit counts: a is an ancestor of b (or b itself) when
        // enter[a] <= enter[b] and leave[b] <= leave[a].
        let (mut enter, mut leave, mut root) = (vec![0; n], vec![0; n], vec![0; n]);
        let mut clock = 0;
        for &r in &roots {
            let mut stack = vec![(r, false)];
            while let Some((j, done)) = stack.pop() {
                if done {
                    leave[j] = clock;
                    clock += 1;
                    continue;
                }
                enter[j] = clock;
                clock += 1;
                root[j] = r;
                stack.push((j, true));
                stack.extend(children[j].iter().rev().map(|&c| (c, false)));
            }
        }
        let mut joint = Vec::with_capacity(self.dofs());
        for (j, jt) in self.joints.iter().enumerate() {
            joint.extend(std::iter::repeat_n(j, jt.kind.dofs()));
        }
        CoordinateCoupling {
            joint,
            enter,
            leave,
            root,
        }
    }

    /// The dof tree of a system without spherical or free joints.
    pub(crate) fn dof_tree(&self) -> Option<&Arc<DofTree>> {
        self.dof_tree.as_ref()
    }

    /// The joint whose child is body `k`.
    pub fn joint_of_body(&self, k: usize) -> usize {
        self.joint_of_body[k]
    }

    /// Index of the body called `name`.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// Number n of redundant coordinates (12 per body).
    pub fn coordinates(&self) -> usize {
        BODY_COORDINATES * self.bodies.len()
    }

    /// Number m of holonomic constraints (6 internal per body plus the joints').
    pub fn constraint_count(&self) -> usize {
        6 * self.bodies.len()
            + self
                .joints
                .iter()
                .map(|j| j.kind.constraints())
                .sum::<usize>()
    }

    /// Degrees of freedom n - m.
    pub fn dofs(&self) -> usize {
        self.joints.iter().map(|j| j.kind.dofs()).sum()
    }

    /// Diagonal of the constant mass matrix M (n entries).
    pub fn mass_diagonal(&self) -> Vec<f64> {
        self.bodies.iter().flat_map(|b| b.mass_diagonal()).collect()
    }

    /// Total mass \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// The constant gradient of the gravitational potential V(q) = - sum_k m_k g . phi_k:
    /// dV/dphi_k = - m_k g, zero for the directors.
    pub fn potential_gradient(&self) -> Vec<f64> {
        let mut grad = vec![0.0; self.coordinates()];
        for (k, body) in self.bodies.iter().enumerate() {
            for i in 0..3 {
                grad[BODY_COORDINATES * k + i] = -body.mass * self.gravity[i];
            }
        }
        grad
    }

    /// Gravitational potential V(q) = - sum_k m_k g . phi_k \[J\].
    pub fn potential(&self, q: &[f64]) -> f64 {
        self.potential_gradient()
            .iter()
            .zip(q)
            .map(|(a, b)| a * b)
            .sum()
    }
}

fn normalise_axes(joint: &mut Joint) -> Result<(), SystemError> {
    let name = joint.name.clone();
    let unit = |a: &mut Vector3<f64>, which: &str| -> Result<(), SystemError> {
        let n = a.norm();
        if !(n.is_finite() && n > 1e-12) {
            return Err(SystemError::BadAxis {
                joint: name.clone(),
                reason: format!("{which} axis must be a finite nonzero vector"),
            });
        }
        *a /= n;
        Ok(())
    };
    match &mut joint.kind {
        JointKind::Revolute { axis } => unit(axis, "the")?,
        JointKind::Universal { first, second } => {
            unit(first, "first")?;
            unit(second, "second")?;
            if first.dot(second).abs() > 1e-9 {
                return Err(SystemError::BadAxis {
                    joint: name.clone(),
                    reason: "universal axes must be orthogonal".into(),
                });
            }
        }
        JointKind::Spherical | JointKind::Fixed | JointKind::Free => {}
    }
    Ok(())
}
