//! What a report needs to know about the model, stored in `solution.json` so that `plot`
//! can draw any model from its solution files alone: the kind of every generalised
//! coordinate (for units), the skeleton of every body at every node, the paths of the
//! target points and of the body points a scenario names, the potential energy, the
//! scenario's report options, and the discretisation-quality section.
//!
//! All of it is optional in a file (`#[serde(default)]`): a figure whose data is missing is
//! left out of a report with a line that says why.
use crate::mechanics::{BodyPoint, JointKind, MultibodySystem};
use crate::ocp::{Iterate, OptimalControlProblem};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

pub use crate::scenario::report::{ProjectionPlane, ReportOptions, SpiralOptions};

/// The kind of a generalised coordinate: an angle \[rad\] (its generalised force a torque
/// \[N m\]) or a length \[m\] (a force \[N\]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CoordinateKind {
    /// A rotation \[rad\]; its generalised force is a torque \[N m\].
    #[default]
    Angle,
    /// A translation \[m\]; its generalised force is a force \[N\].
    Length,
}

impl CoordinateKind {
    /// The unit of the coordinate: `rad` or `m`.
    pub fn unit(self) -> &'static str {
        match self {
            CoordinateKind::Angle => "rad",
            CoordinateKind::Length => "m",
        }
    }
    /// The unit of its generalised force: `N m` or `N`.
    pub fn force_unit(self) -> &'static str {
        match self {
            CoordinateKind::Angle => "N m",
            CoordinateKind::Length => "N",
        }
    }
    /// The symbol of its generalised force: `tau` (torque) or `f` (force).
    pub fn force_symbol(self) -> &'static str {
        match self {
            CoordinateKind::Angle => "tau",
            CoordinateKind::Length => "f",
        }
    }
}

/// The kind of every generalised coordinate of a system, in coordinate order: revolute and
/// universal joints and the rotation vector of spherical and free joints are angles, the
/// first three coordinates of a free joint (its translation) lengths.
pub fn coordinate_kinds(system: &MultibodySystem) -> Vec<CoordinateKind> {
    let mut kinds = vec![CoordinateKind::Angle; system.dofs()];
    for (j, joint) in system.joints().iter().enumerate() {
        if let JointKind::Free = joint.kind {
            let o = system.dof_offset(j);
            for kind in &mut kinds[o..o + 3] {
                *kind = CoordinateKind::Length;
            }
        }
    }
    kinds
}

/// A body's skeleton at every node: world positions \[m\] of its inboard joint point
/// (first), then of its outboard joint points and its distal end (the centre of mass for
/// a body without a shape). A drawing joins the first point to each of the others.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BodyTrack {
    /// The body's name.
    pub name: String,
    /// `points[n][k]`: point k at node n \[m\].
    pub points: Vec<Vec<[f64; 3]>>,
}

/// The skeleton points of body `k` in its geometry frame: inboard joint point, outboard
/// joint points, distal end (duplicates within 1e-12 m dropped).
pub fn skeleton_points(system: &MultibodySystem, k: usize) -> Vec<Vector3<f64>> {
    let joints = system.joints();
    let mut out = vec![joints[system.joint_of_body(k)].child_point];
    for j in joints.iter().filter(|j| j.parent == Some(k)) {
        out.push(j.parent_point);
    }
    let body = &system.bodies()[k];
    out.push(match &body.shape {
        Some(shape) => shape.distal_end(),
        None => body.centre_of_mass,
    });
    let mut unique: Vec<Vector3<f64>> = Vec::new();
    for p in out {
        if unique.iter().all(|u| (u - p).norm() > 1e-12) {
            unique.push(p);
        }
    }
    unique
}

/// The skeleton of every body at every node of a trajectory.
pub fn body_tracks(system: &MultibodySystem, trajectory: &Iterate) -> Vec<BodyTrack> {
    (0..system.bodies().len())
        .map(|k| {
            let points: Vec<BodyPoint> = skeleton_points(system, k)
                .iter()
                .map(|p| BodyPoint::new(system, k, p))
                .collect();
            BodyTrack {
                name: system.bodies()[k].name.clone(),
                points: trajectory
                    .nodes
                    .iter()
                    .map(|node| {
                        points
                            .iter()
                            .map(|p| p.position(node.q.as_slice()).into())
                            .collect()
                    })
                    .collect(),
            }
        })
        .collect()
}

/// Why a point is followed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PointRole {
    /// A target point of the problem (it must reach `target` at t_N).
    #[default]
    Target,
    /// A body point the scenario names in `[[report.points]]`.
    Named,
}

/// The path of a body point at every node.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PointTrack {
    /// Its name (a target point: the body's name; a named point: the scenario's name).
    pub name: String,
    /// Target point or named point.
    pub role: PointRole,
    /// The body carrying it.
    pub body: String,
    /// Its world position at every node \[m\].
    pub positions: Vec<[f64; 3]>,
    /// Where it must be at t_N \[m\] (target points).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<[f64; 3]>,
}

/// The path of `point` along a trajectory.
pub fn point_track(
    system: &MultibodySystem,
    name: &str,
    role: PointRole,
    point: &BodyPoint,
    target: Option<&Vector3<f64>>,
    trajectory: &Iterate,
) -> PointTrack {
    PointTrack {
        name: name.to_string(),
        role,
        body: system.bodies()[point.body].name.clone(),
        positions: trajectory
            .nodes
            .iter()
            .map(|node| point.position(node.q.as_slice()).into())
            .collect(),
        target: target.map(|t| (*t).into()),
    }
}

/// The paths of the problem's target points, each named after its body (with `#k` when a
/// body carries several).
pub fn target_tracks(problem: &OptimalControlProblem, trajectory: &Iterate) -> Vec<PointTrack> {
    let system = &problem.system;
    let targets = problem.target.points();
    targets
        .iter()
        .enumerate()
        .map(|(i, (point, position))| {
            let body = &system.bodies()[point.body].name;
            let same = targets.iter().filter(|(p, _)| p.body == point.body).count();
            let name = if same > 1 {
                format!("{body}#{}", i + 1)
            } else {
                body.clone()
            };
            point_track(
                system,
                &name,
                PointRole::Target,
                point,
                Some(position),
                trajectory,
            )
        })
        .collect()
}

/// Potential energy V(F(u_n)) + V_s(u_n) (gravity and joint springs) at every node \[J\].
pub fn potential_energies(system: &MultibodySystem, trajectory: &Iterate) -> Vec<f64> {
    trajectory
        .nodes
        .iter()
        .zip(&trajectory.u)
        .map(|(node, u)| system.potential(node.q.as_slice()) + system.spring_energy(u))
        .collect()
}

/// The discretisation-quality section (the solver's, re-exported for the figures).
pub use crate::ocp::Quality;
