//! The optional `[report]` table of a scenario file: what the reports draw beyond what
//! every model gets.
//!
//! ```toml
//! [report]
//! label = "finger"          # what the model is called in titles (default "model")
//! plane = "yz"              # projection of snapshots and animations: "xy", "yz", "xz"
//!                           # (first axis to the right), or a normal [nx, ny, nz];
//!                           # default: the best-fitting plane of the motion
//! paper_table2 = true       # the index-finger paper's Table 2 column (the finger only)
//!
//! [[report.points]]         # body points whose paths are drawn (besides the targets)
//! name = "PIP"
//! body = "medial"
//! point = [0.0, 0.0, 0.0]   # in the body's geometry frame (default: its distal end)
//!
//! [report.spiral]           # the log-spiral comparison (only when asked for)
//! point = "distal"          # a target point (its body's name) or a named point
//!                           # (default: the first target point)
//! pole = [0.0, 0.0, 0.0]    # the pole [m] in the world frame (default the origin) ...
//! pole_body = "proximal"    # ... or a body point, taken at t_0
//! pole_point = [0.0, 0.0, 0.0]
//! pole_label = "MCP"        # for labels (default "pole")
//! plane = "yz"              # the plane of the polar angle, as `plane` above
//! ```
use super::convert::Scenario;
use super::error::ScenarioError;
use super::schema::ShapeSpec;
use crate::mechanics::BodyPoint;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// The `[report]` table.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportSpec {
    /// What the model is called in titles.
    pub label: Option<String>,
    /// The projection plane of snapshots and animations.
    pub plane: Option<PlaneSpec>,
    /// The paper's Table 2 column.
    #[serde(default)]
    pub paper_table2: bool,
    /// Named body points.
    #[serde(default)]
    pub points: Vec<NamedPointSpec>,
    /// The log-spiral comparison.
    pub spiral: Option<SpiralSpec>,
}

/// A plane: two world axes by name (`"yz"`) or a normal.
#[derive(Clone, Debug, Deserialize)]
#[serde(
    untagged,
    expecting = "expected \"xy\", \"yz\", \"xz\" (or reversed) or a normal [nx, ny, nz]"
)]
pub enum PlaneSpec {
    /// Two axis letters.
    Axes(String),
    /// A normal vector.
    Normal([f64; 3]),
}

/// A named body point.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NamedPointSpec {
    /// Its name in figures.
    pub name: String,
    /// The body carrying it.
    pub body: String,
    /// The point in the body's geometry frame \[m\] (default: its distal end).
    pub point: Option<[f64; 3]>,
}

/// The log-spiral comparison.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpiralSpec {
    /// The followed point's name.
    pub point: Option<String>,
    /// The pole in the world frame \[m\].
    pub pole: Option<[f64; 3]>,
    /// Or the body carrying the pole ...
    pub pole_body: Option<String>,
    /// ... and the point on it \[m\] (default its geometry origin).
    pub pole_point: Option<[f64; 3]>,
    /// The pole's label.
    pub pole_label: Option<String>,
    /// The plane of the polar angle.
    pub plane: Option<PlaneSpec>,
}

/// The resolved report settings of a scenario.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReportSettings {
    /// The options stored in every solution file.
    pub options: ReportOptions,
    /// The named body points.
    pub points: Vec<(String, BodyPoint)>,
}

fn plane(file: &str, field: &str, spec: &PlaneSpec) -> Result<ProjectionPlane, ScenarioError> {
    let bad = |message: String| ScenarioError::invalid(file, field, message);
    match spec {
        PlaneSpec::Axes(s) => {
            let axis = |c: char| match c {
                'x' => Some(0),
                'y' => Some(1),
                'z' => Some(2),
                _ => None,
            };
            let cs: Vec<Option<usize>> = s.chars().map(axis).collect();
            match cs.as_slice() {
                [Some(a), Some(b)] if a != b => Ok(ProjectionPlane::axes(*a, *b)),
                _ => Err(bad(format!(
                    "`{s}` is not a plane (fix: give two different axes, e.g. \"yz\", or a normal [nx, ny, nz])"
                ))),
            }
        }
        PlaneSpec::Normal(n) => ProjectionPlane::with_normal(*n).ok_or_else(|| {
            bad(format!(
                "normal {n:?} is zero or not finite (fix: give a non-zero normal)"
            ))
        }),
    }
}

/// The report settings of a converted scenario (from `scenario.spec.report`); errors name
/// the field under `report`.
pub fn report_settings(scenario: &Scenario) -> Result<ReportSettings, ScenarioError> {
    let Some(spec) = &scenario.spec.report else {
        return Ok(ReportSettings::default());
    };
    let file = scenario.file.as_str();
    let system = &scenario.problem.system;
    let body = |field: &str, name: &str| {
        system.body_index(name).ok_or_else(|| {
            let names: Vec<&str> = system.bodies().iter().map(|b| b.name.as_str()).collect();
            ScenarioError::invalid(
                file,
                field,
                format!("no body `{name}` (fix: name one of {})", names.join(", ")),
            )
        })
    };
    let distal_end = |k: usize| -> Vector3<f64> {
        match scenario.spec.bodies.get(k).map(|b| &b.shape) {
            Some(ShapeSpec::Given {
                distal_end,
                centre_of_mass,
                ..
            }) => Vector3::from(distal_end.unwrap_or(*centre_of_mass)),
            _ => system.bodies()[k]
                .shape
                .as_ref()
                .map(|s| s.distal_end())
                .unwrap_or(system.bodies()[k].centre_of_mass),
        }
    };
    let finite = |field: &str, p: [f64; 3]| {
        if p.iter().all(|v| v.is_finite()) {
            Ok(Vector3::from(p))
        } else {
            Err(ScenarioError::invalid(
                file,
                field,
                format!("{p:?} holds a non-finite number (fix: give finite coordinates [m])"),
            ))
        }
    };
    let mut points = Vec::new();
    for (i, p) in spec.points.iter().enumerate() {
        let f = |s: &str| format!("report.points[{i}].{s}");
        let k = body(&f("body"), &p.body)?;
        let x = match p.point {
            Some(x) => finite(&f("point"), x)?,
            None => distal_end(k),
        };
        if points
            .iter()
            .any(|(n, _): &(String, BodyPoint)| *n == p.name)
        {
            return Err(ScenarioError::invalid(
                file,
                f("name"),
                format!("`{}` is given twice (fix: give unique names)", p.name),
            ));
        }
        points.push((p.name.clone(), BodyPoint::new(system, k, &x)));
    }
    let mut options = ReportOptions {
        label: spec.label.clone(),
        plane: spec
            .plane
            .as_ref()
            .map(|p| plane(file, "report.plane", p))
            .transpose()?,
        spiral: None,
        paper_table2: spec.paper_table2,
    };
    if let Some(s) = &spec.spiral {
        let targets: Vec<String> = scenario
            .problem
            .target
            .points()
            .iter()
            .map(|(p, _)| system.bodies()[p.body].name.clone())
            .collect();
        let point = match &s.point {
            Some(name) => {
                if !targets.contains(name) && !points.iter().any(|(n, _)| n == name) {
                    return Err(ScenarioError::invalid(
                        file,
                        "report.spiral.point",
                        format!("`{name}` is neither a target point (its body's name) nor a point of [[report.points]] (fix: name one of them)"),
                    ));
                }
                name.clone()
            }
            None => targets.first().cloned().ok_or_else(|| {
                ScenarioError::invalid(
                    file,
                    "report.spiral.point",
                    "the scenario has no target point to follow (fix: name a point of [[report.points]])",
                )
            })?,
        };
        let pole = match (&s.pole, &s.pole_body) {
            (Some(_), Some(_)) => {
                return Err(ScenarioError::invalid(
                    file,
                    "report.spiral.pole",
                    "give `pole` or `pole_body`, not both (fix: remove one)",
                ))
            }
            (Some(p), None) => finite("report.spiral.pole", *p)?,
            (None, Some(b)) => {
                let k = body("report.spiral.pole_body", b)?;
                let x = match s.pole_point {
                    Some(x) => finite("report.spiral.pole_point", x)?,
                    None => Vector3::zeros(),
                };
                let q = system.configuration_of(&scenario.problem.initial.u);
                BodyPoint::new(system, k, &x).position(&q)
            }
            (None, None) => Vector3::zeros(),
        };
        let spiral_plane = match &s.plane {
            Some(p) => plane(file, "report.spiral.plane", p)?,
            None => options.plane.clone().ok_or_else(|| {
                ScenarioError::invalid(
                    file,
                    "report.spiral.plane",
                    "is missing and so is report.plane (fix: give the plane of the polar angle, e.g. \"yz\")",
                )
            })?,
        };
        options.spiral = Some(SpiralOptions {
            point,
            pole: pole.into(),
            pole_label: s.pole_label.clone().unwrap_or_else(|| "pole".into()),
            plane: spiral_plane,
        });
    }
    Ok(ReportSettings { options, points })
}

/// A projection plane: two orthonormal world directions and their axis labels.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProjectionPlane {
    /// First in-plane direction (drawn to the right).
    pub e1: [f64; 3],
    /// Second in-plane direction (drawn up).
    pub e2: [f64; 3],
    /// Axis labels without unit, e.g. `["y", "z"]`.
    pub labels: [String; 2],
}

impl ProjectionPlane {
    /// The plane spanned by two world axes (0 = x, 1 = y, 2 = z).
    pub fn axes(a: usize, b: usize) -> Self {
        let e = |i: usize| {
            let mut v = [0.0; 3];
            v[i] = 1.0;
            v
        };
        let name = |i: usize| ["x", "y", "z"][i].to_string();
        ProjectionPlane {
            e1: e(a),
            e2: e(b),
            labels: [name(a), name(b)],
        }
    }

    /// The plane orthogonal to `normal` (any non-zero vector): e1 is the world axis most
    /// orthogonal to the normal projected into the plane, e2 = n x e1.
    pub fn with_normal(normal: [f64; 3]) -> Option<Self> {
        let n = Vector3::from(normal);
        let norm = n.norm();
        if !(norm.is_finite() && norm > 1e-12) {
            return None;
        }
        let n = n / norm;
        let axis = (0..3)
            .min_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs()))
            .unwrap_or(0);
        let mut e = Vector3::zeros();
        e[axis] = 1.0;
        let e1 = (e - n * n.dot(&e)).normalize();
        let e2 = n.cross(&e1);
        Some(ProjectionPlane {
            e1: e1.into(),
            e2: e2.into(),
            labels: [
                format!("along {}", fmt_dir(&e1)),
                format!("along {}", fmt_dir(&e2)),
            ],
        })
    }

    /// The best-fitting plane of a cloud of points: e1 and e2 the principal directions of
    /// largest and second-largest spread (each with its largest component positive), so
    /// that the drawing loses the least; None for fewer than two points.
    pub fn best_fitting(points: &[[f64; 3]]) -> Option<Self> {
        if points.len() < 2 {
            return None;
        }
        let mean = points
            .iter()
            .fold(Vector3::zeros(), |m, p| m + Vector3::from(*p))
            / points.len() as f64;
        let mut cov = nalgebra::Matrix3::zeros();
        for p in points {
            let d = Vector3::from(*p) - mean;
            cov += d * d.transpose();
        }
        let eig = nalgebra::SymmetricEigen::new(cov);
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
        let dir = |i: usize| {
            let v: Vector3<f64> = eig.eigenvectors.column(order[i]).into();
            let big = (0..3)
                .max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
                .unwrap_or(0);
            if v[big] < 0.0 {
                -v
            } else {
                v
            }
        };
        let (e1, e2) = (dir(0), dir(1));
        if !(e1.iter().chain(e2.iter()).all(|v| v.is_finite())) {
            return None;
        }
        // A world-axis plane when the fit is one (labels stay readable).
        for (a, b) in [(0, 1), (1, 2), (0, 2)] {
            let plane = ProjectionPlane::axes(a, b);
            let (p1, p2) = (Vector3::from(plane.e1), Vector3::from(plane.e2));
            let n = p1.cross(&p2);
            if e1.dot(&n).abs() < 1e-9 && e2.dot(&n).abs() < 1e-9 {
                return Some(plane);
            }
        }
        Some(ProjectionPlane {
            e1: e1.into(),
            e2: e2.into(),
            labels: [
                format!("along {}", fmt_dir(&e1)),
                format!("along {}", fmt_dir(&e2)),
            ],
        })
    }

    /// The in-plane coordinates (p . e1, p . e2) \[m\] of a world point.
    pub fn project(&self, p: &[f64; 3]) -> (f64, f64) {
        let dot = |e: &[f64; 3]| e[0] * p[0] + e[1] * p[1] + e[2] * p[2];
        (dot(&self.e1), dot(&self.e2))
    }
}

fn fmt_dir(v: &Vector3<f64>) -> String {
    format!("({:.2}, {:.2}, {:.2})", v[0], v[1], v[2])
}

/// The log-spiral comparison a scenario asks for (`[report.spiral]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpiralOptions {
    /// Name of the followed point (the name of one of the solution file's `points`).
    pub point: String,
    /// The pole \[m\] (world position, fixed).
    pub pole: [f64; 3],
    /// What the pole is, for labels (e.g. `MCP`).
    pub pole_label: String,
    /// The plane of the polar angle: theta is measured from e1 towards e2.
    pub plane: ProjectionPlane,
}

/// A scenario's report options (the `[report]` table), as stored in the solution file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReportOptions {
    /// What the model is called in titles (e.g. `finger`; default `model`).
    pub label: Option<String>,
    /// The projection plane of snapshots and animations (default: the best-fitting plane).
    pub plane: Option<ProjectionPlane>,
    /// The log-spiral comparison (only when the scenario asks for it).
    pub spiral: Option<SpiralOptions>,
    /// Whether the paper's Table 2 column belongs in the tables (the index finger only).
    pub paper_table2: bool,
}

impl ReportOptions {
    /// The model's label for titles.
    pub fn label(&self) -> &str {
        self.label.as_deref().unwrap_or("model")
    }
}
