//! Building a multibody system in code: bodies from shapes, joints between them.
//!
//! ```
//! use dmocc::mechanics::builder::{SystemBuilder, BASE};
//! use dmocc::mechanics::{Matter, Shape};
//! let rod = Shape::Cylinder { length: 0.5, radius: 0.02 };
//! let mut b = SystemBuilder::new([0.0, 0.0, -9.81]);
//! let upper = b.body("upper", rod.clone(), Matter::Mass(1.0)).unwrap();
//! let lower = b.body("lower", rod, Matter::Mass(1.0)).unwrap();
//! b.revolute("shoulder", BASE, upper, [1.0, 0.0, 0.0]);
//! b.revolute("elbow", upper, lower, [1.0, 0.0, 0.0]); // at the upper rod's distal end
//! let system = b.build().unwrap();
//! assert_eq!((system.coordinates(), system.constraint_count(), system.dofs()), (24, 22, 2));
//! ```
use super::body::RigidBody;
use super::joint::{Joint, JointKind};
use super::shape::{MassError, MassProperties, Matter, Shape};
use super::system::{JointSprings, MultibodySystem, SystemError};
use nalgebra::Vector3;

/// A body handle of a [`SystemBuilder`], or [`BASE`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BodyId(Option<usize>);

/// The fixed base.
pub const BASE: BodyId = BodyId(None);

impl BodyId {
    /// The body's index in the built system (None for [`BASE`]).
    pub fn index(self) -> Option<usize> {
        self.0
    }
}

/// A body named by a [`BodyId`] of the [`SystemBuilder`] or by its index in the system:
/// what `ProblemBuilder` takes wherever it names a body.
pub trait BodyRef {
    /// The body's index (None for the base).
    fn body_index(&self) -> Option<usize>;
}

impl BodyRef for BodyId {
    fn body_index(&self) -> Option<usize> {
        self.0
    }
}

impl BodyRef for usize {
    fn body_index(&self) -> Option<usize> {
        Some(*self)
    }
}

/// Collects bodies and joints; [`SystemBuilder::build`] checks them into a
/// [`MultibodySystem`].
#[derive(Clone, Debug)]
pub struct SystemBuilder {
    gravity: Vector3<f64>,
    bodies: Vec<RigidBody>,
    distal_ends: Vec<Vector3<f64>>,
    joints: Vec<Joint>,
    springs: Option<JointSprings>,
    /// Per-joint springs of [`SystemBuilder::joint_spring`].
    joint_springs: Vec<JointSpring>,
}

/// One joint's spring and damper: K, C and u_rest \[rad\] per degree of freedom.
#[derive(Clone, Debug)]
struct JointSpring {
    joint: usize,
    stiffness: Vec<f64>,
    damping: Vec<f64>,
    rest: Vec<f64>,
}

impl SystemBuilder {
    /// An empty system under uniform gravity g \[m/s^2\].
    pub fn new(gravity: [f64; 3]) -> Self {
        SystemBuilder {
            gravity: Vector3::from(gravity),
            bodies: Vec::new(),
            distal_ends: Vec::new(),
            joints: Vec::new(),
            springs: None,
            joint_springs: Vec::new(),
        }
    }

    /// Adds a uniformly filled body; its next joint defaults to its distal end.
    pub fn body(&mut self, name: &str, shape: Shape, matter: Matter) -> Result<BodyId, MassError> {
        let end = shape.distal_end();
        self.bodies
            .push(RigidBody::from_shape(name, shape, matter)?);
        self.distal_ends.push(end);
        Ok(BodyId(Some(self.bodies.len() - 1)))
    }

    /// Adds a body of given mass properties; `distal_end` is where its next joint sits by
    /// default (geometry frame).
    pub fn body_with_inertia(
        &mut self,
        name: &str,
        props: &MassProperties,
        distal_end: [f64; 3],
    ) -> Result<BodyId, MassError> {
        self.bodies
            .push(RigidBody::from_mass_properties(name, props)?);
        self.distal_ends.push(Vector3::from(distal_end));
        Ok(BodyId(Some(self.bodies.len() - 1)))
    }

    /// Adds a joint of any kind at the parent's distal end (the origin for the base) and the
    /// child's geometry origin; returns its index (adjust the points with
    /// [`SystemBuilder::joint_points`]).
    pub fn joint(&mut self, name: &str, kind: JointKind, parent: BodyId, child: BodyId) -> usize {
        let parent_point = parent
            .0
            .map(|p| self.distal_ends[p])
            .unwrap_or_else(Vector3::zeros);
        self.joints.push(Joint {
            name: name.to_string(),
            kind,
            parent: parent.0,
            child: child.0.unwrap_or(usize::MAX),
            parent_point,
            child_point: Vector3::zeros(),
        });
        self.joints.len() - 1
    }

    /// A revolute joint about `axis` (parent's geometry frame).
    pub fn revolute(&mut self, name: &str, parent: BodyId, child: BodyId, axis: [f64; 3]) -> usize {
        let kind = JointKind::Revolute {
            axis: Vector3::from(axis),
        };
        self.joint(name, kind, parent, child)
    }

    /// A universal joint: `first` fixed in the parent, `second` fixed in the child.
    pub fn universal(
        &mut self,
        name: &str,
        parent: BodyId,
        child: BodyId,
        first: [f64; 3],
        second: [f64; 3],
    ) -> usize {
        let kind = JointKind::Universal {
            first: Vector3::from(first),
            second: Vector3::from(second),
        };
        self.joint(name, kind, parent, child)
    }

    /// A spherical joint (any rotation about the joint point; three rotation-vector
    /// coordinates).
    pub fn spherical(&mut self, name: &str, parent: BodyId, child: BodyId) -> usize {
        self.joint(name, JointKind::Spherical, parent, child)
    }

    /// A fixed joint (the child welded to the parent; no coordinate).
    pub fn fixed(&mut self, name: &str, parent: BodyId, child: BodyId) -> usize {
        self.joint(name, JointKind::Fixed, parent, child)
    }

    /// A free joint (translation of the joint point in the parent's frame \[m\], then a
    /// rotation vector \[rad\]; six coordinates).
    pub fn free(&mut self, name: &str, parent: BodyId, child: BodyId) -> usize {
        self.joint(name, JointKind::Free, parent, child)
    }

    /// The distal end of `body` (geometry frame): where its next joint sits by default, and
    /// the point a scenario's `[target]` takes when it names no `point` (None for the base).
    pub fn distal_end(&self, body: BodyId) -> Option<[f64; 3]> {
        body.0.map(|k| self.distal_ends[k].into())
    }

    /// Sets where joint `joint` sits on its parent and on its child (geometry frames).
    pub fn joint_points(&mut self, joint: usize, parent_point: [f64; 3], child_point: [f64; 3]) {
        self.joints[joint].parent_point = Vector3::from(parent_point);
        self.joints[joint].child_point = Vector3::from(child_point);
    }

    /// Adds linear joint springs and dampers (one entry per degree of freedom of the whole
    /// system); replaces any [`SystemBuilder::joint_spring`].
    pub fn springs(&mut self, springs: JointSprings) {
        self.springs = Some(springs);
        self.joint_springs.clear();
    }

    /// A visco-elastic element on joint `joint` (a scenario joint's `stiffness`,
    /// `damping` and `rest_deg`): the generalised force f_i = -K_i (u_i - u_rest,i) - C_i
    /// udot_i on each of its degrees of freedom; one value per degree of freedom of the
    /// joint, or one value for all of them. Stiffness in N m/rad (N/m on a free joint's
    /// translations), damping in N m s/rad, rest angles in degrees (as the scenario files;
    /// a free joint's translations in m). Joints without an entry get K = C = 0, rest 0;
    /// when every K and C is zero the system has no springs, as from a scenario file.
    pub fn joint_spring(
        &mut self,
        joint: usize,
        stiffness: &[f64],
        damping: &[f64],
        rest_deg: &[f64],
    ) -> &mut Self {
        let rest = rest_deg.iter().map(|v| v.to_radians()).collect();
        self.joint_springs.push(JointSpring {
            joint,
            stiffness: stiffness.to_vec(),
            damping: damping.to_vec(),
            rest,
        });
        self.springs = None;
        self
    }

    /// The springs of every [`SystemBuilder::joint_spring`], one entry per degree of
    /// freedom in joint order (None when every K and C is zero).
    fn assembled_springs(&self) -> Result<Option<JointSprings>, SystemError> {
        let mut s = JointSprings {
            stiffness: Vec::new(),
            damping: Vec::new(),
            rest: Vec::new(),
        };
        for (j, joint) in self.joints.iter().enumerate() {
            let dofs = joint.kind.dofs();
            let entry = self.joint_springs.iter().rev().find(|e| e.joint == j);
            let per_dof = |v: Option<&Vec<f64>>, what: &str| -> Result<Vec<f64>, SystemError> {
                match v.map(Vec::as_slice) {
                    None | Some([]) => Ok(vec![0.0; dofs]),
                    Some([x]) => Ok(vec![*x; dofs]),
                    Some(list) if list.len() == dofs => Ok(list.to_vec()),
                    Some(list) => Err(SystemError::Springs(format!(
                        "joint `{}`: {what} has {} entries, the joint has {dofs} degree(s) of freedom (give one value or {dofs})",
                        joint.name,
                        list.len()
                    ))),
                }
            };
            s.stiffness
                .extend(per_dof(entry.map(|e| &e.stiffness), "stiffness")?);
            s.damping
                .extend(per_dof(entry.map(|e| &e.damping), "damping")?);
            s.rest.extend(per_dof(entry.map(|e| &e.rest), "rest_deg")?);
        }
        if let Some(j) = self
            .joint_springs
            .iter()
            .map(|e| e.joint)
            .find(|&j| j >= self.joints.len())
        {
            return Err(SystemError::Springs(format!(
                "joint_spring names joint {j}, the builder has {} joints",
                self.joints.len()
            )));
        }
        let any = s.stiffness.iter().chain(&s.damping).any(|&x| x != 0.0);
        Ok(any.then_some(s))
    }

    /// Checks the tree and builds the system.
    pub fn build(self) -> Result<MultibodySystem, SystemError> {
        let springs = match &self.springs {
            Some(s) => Some(s.clone()),
            None => self.assembled_springs()?,
        };
        let system = MultibodySystem::new(self.bodies, self.joints, self.gravity)?;
        match springs {
            Some(s) => system.with_springs(s),
            None => Ok(system),
        }
    }
}
