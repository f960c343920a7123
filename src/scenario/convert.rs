//! From a parsed scenario file to the model: bodies, joints, system, problem, settings.
//! Every check of physical and logical sense lives here.
use super::error::ScenarioError;
use super::schema::*;
use crate::ipopt::OptionValue;
use crate::mechanics::{
    BodyPoint, Joint, JointKind, JointSprings, MassProperties, Matter, MultibodySystem, RigidBody,
    Shape, SystemError,
};
use crate::ocp::criteria::{criterion_by_name, Criterion, CRITERION_NAMES};
use crate::ocp::initial_guess::inverse_kinematics;
use crate::ocp::solve::SolveOptions;
use crate::ocp::{InitialConfiguration, OptimalControlProblem, PathConstraint, Target};
use nalgebra::{Matrix3, Vector3};

/// A scenario ready to solve.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Its name.
    pub name: String,
    /// Its description.
    pub description: String,
    /// The file it came from.
    pub file: String,
    /// The optimal control problem.
    pub problem: OptimalControlProblem,
    /// The name of every generalised coordinate.
    pub dof_names: Vec<String>,
    /// Solver settings.
    pub options: SolveOptions,
    /// The body point of the Cartesian criteria (the target point by default).
    pub point: Option<BodyPoint>,
    /// The parsed file (for overrides such as another criterion).
    pub spec: ScenarioFile,
    /// The muscle-driven problem, when the file has `[[muscles]]` (its base is `problem`).
    pub muscles: Option<crate::ocp::muscle_driven::MuscleDrivenProblem>,
    /// The `[report]` options and named body points.
    pub report: super::report::ReportSettings,
}

struct Ctx<'a> {
    file: &'a str,
}

impl Ctx<'_> {
    /// An error at `field`: what is wrong, and the fix.
    fn err(
        &self,
        field: impl Into<String>,
        message: impl std::fmt::Display,
        fix: impl std::fmt::Display,
    ) -> ScenarioError {
        ScenarioError::invalid(self.file, field, format!("{message} (fix: {fix})"))
    }

    /// `Err` at `field` when Ipopt would not find the linear solver `name`
    /// ([`crate::ipopt::linear_solver_availability`]: its message is "what; fix").
    fn linear_solver(&self, field: &str, name: &str) -> Result<(), ScenarioError> {
        crate::ipopt::linear_solver_availability(name).map_err(|why| {
            let (what, fix) = why.rsplit_once("; ").unwrap_or((why.as_str(), ""));
            self.err(field, what, fix)
        })
    }

    fn positive(&self, field: String, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(
                field,
                format!("must be a positive finite number, got {}", num(v)),
                "give a number > 0 (not nan or inf)",
            ))
        }
    }

    fn finite<const K: usize>(
        &self,
        field: String,
        v: [f64; K],
    ) -> Result<[f64; K], ScenarioError> {
        if v.iter().all(|x| x.is_finite()) {
            Ok(v)
        } else {
            Err(self.err(
                field,
                format!("must hold finite numbers, got {}", nums(&v)),
                "replace nan and inf by finite numbers",
            ))
        }
    }
}

fn per_dof<T: Clone>(
    ctx: &Ctx,
    field: String,
    value: &Option<PerDof<T>>,
    dofs: usize,
    default: T,
) -> Result<Vec<T>, ScenarioError> {
    match value {
        None => Ok(vec![default; dofs]),
        Some(PerDof::One(v)) if dofs == 1 => Ok(vec![v.clone()]),
        Some(PerDof::One(v)) => Ok(vec![v.clone(); dofs]),
        Some(PerDof::Many(v)) if v.len() == dofs => Ok(v.clone()),
        Some(PerDof::Many(v)) => Err(ctx.err(
            field,
            format!(
                "has {} entries, the joint has {dofs} degree(s) of freedom",
                v.len()
            ),
            format!("give one value, or a list of exactly {dofs} (one per degree of freedom)"),
        )),
    }
}

fn body_from_spec(
    ctx: &Ctx,
    k: usize,
    b: &BodySpec,
) -> Result<(RigidBody, Vector3<f64>), ScenarioError> {
    let f = |s: &str| format!("bodies[{k}].{s}");
    let matter = match (b.density, b.mass) {
        (Some(rho), None) => Matter::Density(ctx.positive(f("density"), rho)?),
        (None, Some(m)) => Matter::Mass(ctx.positive(f("mass"), m)?),
        (Some(_), Some(_)) => {
            return Err(ctx.err(
                f("mass"),
                "the body has both `density` and `mass`",
                "give either `density` or `mass`, not both",
            ))
        }
        (None, None) => {
            return Err(ctx.err(
                f("density"),
                "the body has neither `density` nor `mass`",
                "give the body's `density` [kg/m^3] or `mass` [kg]",
            ))
        }
    };
    let shape = match &b.shape {
        ShapeSpec::Cylinder { length, radius } => Shape::Cylinder {
            length: ctx.positive(f("shape.length"), *length)?,
            radius: ctx.positive(f("shape.radius"), *radius)?,
        },
        ShapeSpec::Cone {
            length,
            radius,
            apex_first,
        } => Shape::Cone {
            length: ctx.positive(f("shape.length"), *length)?,
            radius: ctx.positive(f("shape.radius"), *radius)?,
            apex_first: *apex_first,
        },
        ShapeSpec::Box { size } => {
            for (i, s) in size.iter().enumerate() {
                ctx.positive(f(&format!("shape.size[{i}]")), *s)?;
            }
            Shape::Box { size: *size }
        }
        ShapeSpec::Sphere { radius } => Shape::Sphere {
            radius: ctx.positive(f("shape.radius"), *radius)?,
        },
        ShapeSpec::Given {
            centre_of_mass,
            inertia,
            distal_end,
        } => {
            let Matter::Mass(m) = matter else {
                return Err(ctx.err(
                    f("density"),
                    "a `given` shape has no volume, so a density cannot make its mass",
                    "give the body's `mass` [kg] instead of `density`",
                ));
            };
            let c = Vector3::from(ctx.finite(f("shape.centre_of_mass"), *centre_of_mass)?);
            for (r, row) in inertia.iter().enumerate() {
                ctx.finite(f(&format!("shape.inertia[{r}]")), *row)?;
            }
            let j = Matrix3::from_fn(|r, s| inertia[r][s]);
            let fix = "give a symmetric positive definite tensor about the centre of mass [kg m^2]";
            let props =
                MassProperties::given(m, c, j).map_err(|e| ctx.err(f("shape.inertia"), e, fix))?;
            let body = RigidBody::from_mass_properties(&b.name, &props)
                .map_err(|e| ctx.err(f("shape.inertia"), e, fix))?;
            physical(ctx, &f("shape"), &body)?;
            let end = match distal_end {
                Some(e) => Vector3::from(ctx.finite(f("shape.distal_end"), *e)?),
                None => c,
            };
            return Ok((body, end));
        }
    };
    let body = RigidBody::from_shape(&b.name, shape.clone(), matter)
        .map_err(|e| ctx.err(f("shape"), e, "give positive finite dimensions"))?;
    physical(ctx, &f("shape"), &body)?;
    Ok((body, shape.distal_end()))
}

/// The derived mass and Euler tensor must be positive and finite too (huge or tiny
/// dimensions can overflow or underflow them).
fn physical(ctx: &Ctx, field: &str, body: &RigidBody) -> Result<(), ScenarioError> {
    let ok = |x: f64| x.is_finite() && x > 0.0;
    if ok(body.mass) && body.euler.iter().all(|&e| ok(e)) {
        Ok(())
    } else {
        Err(ctx.err(
            field,
            format!(
                "gives mass {:e} kg and Euler tensor ({:e}, {:e}, {:e}) kg m^2, which are not all positive and finite",
                body.mass, body.euler[0], body.euler[1], body.euler[2]
            ),
            "give dimensions and density or mass of a real body (SI units: m, kg/m^3, kg)",
        ))
    }
}

/// Builds the scenario from its parsed file.
pub fn convert(spec: ScenarioFile, file: &str) -> Result<Scenario, ScenarioError> {
    let ctx = Ctx { file };
    if spec.bodies.is_empty() {
        return Err(ctx.err(
            "bodies",
            "the scenario has no bodies",
            "add at least one [[bodies]] entry",
        ));
    }
    if spec.bodies.len() > super::limits::MAX_BODIES {
        return Err(ctx.err(
            "bodies",
            format!("{} bodies are too many", spec.bodies.len()),
            format!(
                "use at most {} bodies (docs/scale.md)",
                super::limits::MAX_BODIES
            ),
        ));
    }
    let mut bodies = Vec::new();
    let mut ends = Vec::new();
    for (k, b) in spec.bodies.iter().enumerate() {
        if b.name.trim().is_empty() {
            return Err(ctx.err(
                format!("bodies[{k}].name"),
                "the name is empty",
                "give every body a name",
            ));
        }
        if spec.bodies[..k].iter().any(|o| o.name == b.name) || b.name == "base" {
            return Err(ctx.err(
                format!("bodies[{k}].name"),
                format!("`{}` is used twice or is the reserved name `base`", b.name),
                "give every body its own name",
            ));
        }
        let (body, end) = body_from_spec(&ctx, k, b)?;
        bodies.push(body);
        ends.push(end);
    }
    let body_index = |field: String, name: &str| -> Result<Option<usize>, ScenarioError> {
        if name == "base" {
            return Ok(None);
        }
        spec.bodies
            .iter()
            .position(|b| b.name == name)
            .map(Some)
            .ok_or_else(|| {
                let known: Vec<&str> = spec.bodies.iter().map(|b| b.name.as_str()).collect();
                ctx.err(
                    field,
                    format!("names the body `{name}`, which does not exist"),
                    format!("name one of the bodies {known:?} (or `base`)"),
                )
            })
    };
    let mut joints = Vec::new();
    let mut dof_names = Vec::new();
    let (mut lower, mut upper, mut tlo, mut thi, mut initial) =
        (vec![], vec![], vec![], vec![], vec![]);
    let (mut stiffness, mut damping, mut rest) = (vec![], vec![], vec![]);
    let mut joint_bounds_deg = Vec::new();
    for (j, js) in spec.joints.iter().enumerate() {
        let f = |s: &str| format!("joints[{j}].{s}");
        if js.name.trim().is_empty() {
            return Err(ctx.err(f("name"), "the name is empty", "give every joint a name"));
        }
        if spec.joints[..j].iter().any(|o| o.name == js.name) {
            return Err(ctx.err(
                f("name"),
                format!("`{}` is used twice", js.name),
                "give every joint its own name",
            ));
        }
        let parent = body_index(f("parent"), &js.parent)?;
        let child = body_index(f("child"), &js.child)?.ok_or_else(|| {
            ctx.err(
                f("child"),
                "the base cannot be a child",
                "name the body this joint moves",
            )
        })?;
        let axis = |field: &str, a: Option<[f64; 3]>| -> Result<Vector3<f64>, ScenarioError> {
            let a = a.ok_or_else(|| {
                ctx.err(
                    f(field),
                    format!("a {} joint needs `{field}`", js.kind),
                    format!("add `{field} = [x, y, z]`"),
                )
            })?;
            let v = Vector3::from(ctx.finite(f(field), a)?);
            if v.norm() < 1e-12 {
                return Err(ctx.err(
                    f(field),
                    format!("must be a nonzero vector, got {:?}", v.as_slice()),
                    "give the axis direction, e.g. [1.0, 0.0, 0.0]",
                ));
            }
            Ok(v)
        };
        let kind = match js.kind.as_str() {
            "revolute" => JointKind::Revolute {
                axis: axis("axis", js.axis)?,
            },
            "universal" => JointKind::Universal {
                first: axis("axis", js.axis)?,
                second: axis("second_axis", js.second_axis)?,
            },
            "spherical" => JointKind::Spherical,
            "fixed" => JointKind::Fixed,
            "free" => JointKind::Free,
            other => {
                return Err(ctx.err(
                    f("type"),
                    format!("`{other}` is not a joint type"),
                    "use revolute, universal, spherical, fixed or free",
                ))
            }
        };
        let dofs = kind.dofs();
        check_applicable(&ctx, j, js, dofs)?;
        let parent_point = match js.parent_point {
            Some(p) => Vector3::from(ctx.finite(f("parent_point"), p)?),
            None => parent.map(|p| ends[p]).unwrap_or_else(Vector3::zeros),
        };
        let child_point = match js.child_point {
            Some(p) => Vector3::from(ctx.finite(f("child_point"), p)?),
            None => Vector3::zeros(),
        };
        let names = match &js.dof_names {
            Some(n) if n.len() == dofs => n.clone(),
            Some(n) => {
                return Err(ctx.err(
                    f("dof_names"),
                    format!(
                        "has {} names, the joint has {dofs} degree(s) of freedom",
                        n.len()
                    ),
                    format!("give {dofs} names"),
                ))
            }
            None if dofs == 1 => vec![js.name.clone()],
            None => (1..=dofs).map(|i| format!("{}_{i}", js.name)).collect(),
        };
        for (i, n) in names.iter().enumerate() {
            let field = if js.dof_names.is_some() {
                f(&format!("dof_names[{i}]"))
            } else {
                f("name")
            };
            if n.trim().is_empty() || dof_names.contains(n) {
                return Err(ctx.err(
                    field,
                    format!("the angle name `{n}` is empty or used twice"),
                    "give every degree of freedom its own name (`dof_names`)",
                ));
            }
            dof_names.push(n.clone());
        }
        let inf = f64::INFINITY;
        let bounds = per_dof(&ctx, f("bounds_deg"), &js.bounds_deg, dofs, [-inf, inf])?;
        let default_torque = spec.controls.torque_bounds.unwrap_or([-inf, inf]);
        let torques = per_dof(
            &ctx,
            f("torque_bounds"),
            &js.torque_bounds,
            dofs,
            default_torque,
        )?;
        let init = per_dof(&ctx, f("initial_deg"), &js.initial_deg, dofs, 0.0)?;
        let entry = |name: &str, value: &Option<PerDof<[f64; 2]>>, i: usize| match value {
            Some(PerDof::Many(_)) if dofs > 1 => f(&format!("{name}[{i}]")),
            Some(_) => f(name),
            None => "controls.torque_bounds".to_string(),
        };
        for i in 0..dofs {
            let [lo, hi] = bounds[i];
            check_bounds(&ctx, entry("bounds_deg", &js.bounds_deg, i), lo, hi, "deg")?;
            let [a, b] = torques[i];
            check_bounds(
                &ctx,
                entry("torque_bounds", &js.torque_bounds, i),
                a,
                b,
                "N m",
            )?;
            if !init[i].is_finite() || init[i] < lo || init[i] > hi {
                return Err(ctx.err(
                    f("initial_deg"),
                    format!(
                        "initial angle {} deg lies outside the bounds [{}, {}] deg",
                        num(init[i]),
                        num(lo),
                        num(hi)
                    ),
                    "give a finite initial angle within `bounds_deg`, or widen the bounds",
                ));
            }
            joint_bounds_deg.push((lo, hi));
            lower.push(lo.to_radians());
            upper.push(hi.to_radians());
            tlo.push(a);
            thi.push(b);
            initial.push(init[i].to_radians());
        }
        for (field, value, out, deg) in [
            ("stiffness", &js.stiffness, &mut stiffness, false),
            ("damping", &js.damping, &mut damping, false),
            ("rest_deg", &js.rest_deg, &mut rest, true),
        ] {
            let v = per_dof(&ctx, f(field), value, dofs, 0.0)?;
            for x in v {
                if !x.is_finite() || (!deg && x < 0.0) {
                    return Err(ctx.err(
                        f(field),
                        format!(
                            "must be a finite number{}, got {}",
                            if deg { "" } else { " >= 0" },
                            num(x)
                        ),
                        if deg {
                            "give a finite angle in degrees"
                        } else {
                            "give a finite number >= 0 (0: none)"
                        },
                    ));
                }
                out.push(if deg { x.to_radians() } else { x });
            }
        }
        joints.push(Joint {
            name: js.name.clone(),
            kind,
            parent,
            child,
            parent_point,
            child_point,
        });
    }
    let gravity =
        Vector3::from(ctx.finite("gravity".into(), spec.gravity.unwrap_or([0.0, 0.0, -9.81]))?);
    check_tree(&ctx, &spec, &joints)?;
    let mut system = MultibodySystem::new(bodies, joints, gravity).map_err(|e| {
        let (field, fix) = match &e {
            SystemError::BadAxis { joint, reason } => {
                let j = spec.joints.iter().position(|js| &js.name == joint);
                let which = if reason.contains("orthogonal") {
                    "second_axis"
                } else {
                    "axis"
                };
                (
                    j.map(|j| format!("joints[{j}].{which}"))
                        .unwrap_or_else(|| "joints".into()),
                    "give nonzero finite axes; the two axes of a universal joint must be orthogonal",
                )
            }
            _ => ("joints".to_string(), "make the joints a tree on the base"),
        };
        ctx.err(field, &e, fix)
    })?;
    if stiffness.iter().chain(&damping).any(|&x| x != 0.0) {
        system = system
            .with_springs(JointSprings {
                stiffness,
                damping,
                rest,
            })
            .map_err(|e| ctx.err("joints", &e, "give finite stiffness and damping >= 0"))?;
    }
    let d = system.dofs();
    if d == 0 {
        return Err(ctx.err(
            "joints",
            "the system has no degree of freedom: every joint is fixed",
            "make at least one joint revolute, universal or spherical",
        ));
    }
    ctx.positive("time.duration".into(), spec.time.duration)?;
    let (t_lo, t_hi) = crate::ocp::problem::DURATION_RANGE;
    if !(t_lo..=t_hi).contains(&spec.time.duration) {
        return Err(ctx.err(
            "time.duration",
            format!(
                "T = {:e} s is outside [{t_lo:e}, {t_hi:e}] s, where the NLP's scales stay representable",
                spec.time.duration
            ),
            "give the duration in seconds within that range",
        ));
    }
    if spec.time.intervals < 4 {
        return Err(ctx.err(
            "time.intervals",
            format!("N = {} is too small", spec.time.intervals),
            "use at least 4 intervals (the index finger uses 50)",
        ));
    }
    if spec.time.intervals > MAX_INTERVALS {
        return Err(ctx.err(
            "time.intervals",
            format!("N = {} is too large", spec.time.intervals),
            format!("use at most {MAX_INTERVALS} intervals"),
        ));
    }
    nlp_size(&ctx, &system, spec.time.intervals)?;
    let max_step = step_bound(&ctx, &spec.time.max_step_deg)?;
    let momentum =
        |field: &str, m: &Option<MomentumSpec>| -> Result<Option<Vec<f64>>, ScenarioError> {
            let fix = format!("use \"rest\", \"free\" or {d} finite numbers [N m s]");
            match m {
                None => Ok(Some(vec![0.0; d])),
                Some(MomentumSpec::Keyword(k)) if k == "rest" => Ok(Some(vec![0.0; d])),
                Some(MomentumSpec::Keyword(k)) if k == "free" => Ok(None),
                Some(MomentumSpec::Keyword(k)) => {
                    Err(ctx.err(field, format!("`{k}` is not a momentum"), fix))
                }
                Some(MomentumSpec::Values(v)) if v.len() != d => Err(ctx.err(
                    field,
                    format!(
                        "has {} entries, the system has {d} degrees of freedom",
                        v.len()
                    ),
                    fix,
                )),
                Some(MomentumSpec::Values(v)) => match v.iter().position(|x| !x.is_finite()) {
                    Some(i) => Err(ctx.err(
                        format!("{field}[{i}]"),
                        format!("must be a finite number, got {}", num(v[i])),
                        fix,
                    )),
                    None => Ok(Some(v.clone())),
                },
            }
        };
    let initial_momentum = momentum("boundary.initial_momentum", &spec.boundary.initial_momentum)?;
    let final_momentum = momentum("boundary.final_momentum", &spec.boundary.final_momentum)?;
    // A body point: `body` names the body, `point` the point on it (default its distal end).
    let point_of = |body_field: &str,
                    point_field: &str,
                    body: &Option<String>,
                    point: &Option<[f64; 3]>|
     -> Result<Option<(usize, Vector3<f64>)>, ScenarioError> {
        let Some(name) = body else { return Ok(None) };
        let k = body_index(body_field.to_string(), name)?.ok_or_else(|| {
            ctx.err(
                body_field,
                "names the base, which does not move",
                "name a body",
            )
        })?;
        let p = match point {
            Some(p) => Vector3::from(ctx.finite(point_field.to_string(), *p)?),
            None => ends[k],
        };
        Ok(Some((k, p)))
    };
    let mut reach_of_target = None;
    let target = match &spec.target {
        None => Target::None,
        Some(t) if t.rotation_deg.is_some() || t.rotation_axis.is_some() => {
            let (Some(angle), Some(axis)) = (t.rotation_deg, t.rotation_axis) else {
                return Err(ctx.err(
                    "target.rotation_deg",
                    "an orientation target needs both `rotation_axis` and `rotation_deg`",
                    "give the final rotation of the body as an axis and an angle",
                ));
            };
            let axis = Vector3::from(ctx.finite("target.rotation_axis".into(), axis)?);
            if axis.norm() < 1e-12 || !angle.is_finite() {
                return Err(ctx.err("target.rotation_axis", "needs a nonzero axis and a finite angle", "give e.g. rotation_axis = [0, 0, 1], rotation_deg = 90"));
            }
            let name = t.body.clone().ok_or_else(|| {
                ctx.err("target.body", "an orientation target needs the body it turns", "add `body = \"NAME\"`")
            })?;
            let body = body_index("target.body".into(), &name)?
                .ok_or_else(|| ctx.err("target.body", "names the base, which does not turn", "name a body"))?;
            let rotation = crate::mechanics::kinematics::axis_rotation::<f64>(&axis.normalize(), angle.to_radians());
            Target::Orientation { body, rotation }
        }
        Some(t) => match (&t.configuration_deg, &t.position) {
            (Some(c), None) => {
                if c.len() != d {
                    return Err(ctx.err(
                        "target.configuration_deg",
                        format!("has {} angles, the system has {d} degrees of freedom", c.len()),
                        format!("give {d} angles [deg] in the order {dof_names:?}"),
                    ));
                }
                for (i, (&x, &(lo, hi))) in c.iter().zip(&joint_bounds_deg).enumerate() {
                    if !(x.is_finite() && lo <= x && x <= hi) {
                        return Err(ctx.err(
                            format!("target.configuration_deg[{i}]"),
                            format!(
                                "angle `{}` = {} deg is not a finite angle within its bounds [{}, {}] deg",
                                dof_names[i],
                                num(x),
                                num(lo),
                                num(hi)
                            ),
                            "give a finite final angle within the joint's `bounds_deg`",
                        ));
                    }
                }
                Target::Configuration(c.iter().map(|x| x.to_radians()).collect())
            }
            (None, Some(pos)) => {
                let (k, p) = point_of("target.body", "target.point", &t.body, &t.point)?
                    .ok_or_else(|| {
                        ctx.err(
                            "target.body",
                            "a position target needs the body that carries the point",
                            "add `body = \"NAME\"` to [target]",
                        )
                    })?;
                let position = Vector3::from(ctx.finite("target.position".into(), *pos)?);
                let point = BodyPoint::new(&system, k, &p);
                let (base, reach, base_joint) = chain_reach(&system, &point);
                let dist = (position - base).norm();
                let fix = format!(
                    "move the target within {reach:.6} m of the base joint `{}` at {:?} m, or lengthen the chain",
                    base_joint,
                    base.as_slice()
                );
                if !reach.is_finite() || !dist.is_finite() {
                    return Err(ctx.err(
                        "target.position",
                        format!(
                            "the distance {} m to the base joint or the chain's reach {} m is not finite",
                            num(dist),
                            num(reach)
                        ),
                        fix,
                    ));
                }
                if dist > reach * (1.0 + 1e-12) {
                    return Err(ctx.err(
                        "target.position",
                        format!(
                            "lies {} m from the base joint `{base_joint}`, farther than the chain to `{}` can reach: at most {} m (the sum of the distances from the base joint along the chain to the target point)",
                            if dist < 1e6 { distinct_digits(dist, reach).0 } else { num(dist) },
                            spec.bodies[k].name,
                            distinct_digits(dist, reach).1
                        ),
                        fix,
                    ));
                }
                reach_of_target = Some(reach);
                Target::Point { point, position }
            }
            (Some(_), Some(_)) => {
                return Err(ctx.err(
                    "target.configuration_deg",
                    "the target has both `position` and `configuration_deg`",
                    "give either `position` (with `body`) or `configuration_deg`",
                ))
            }
            (None, None) => {
                return Err(ctx.err(
                    "target",
                    "the target has neither `position` nor `configuration_deg`",
                    "give `position` (with `body`) or `configuration_deg`, or remove [target] for a free end",
                ))
            }
        },
    };
    let target = match (&spec.targets, target) {
        (None, target) => target,
        (Some(_), t) if !matches!(t, Target::None) => {
            return Err(ctx.err(
                "targets",
                "the scenario has both [target] and [[targets]]",
                "keep one of them",
            ))
        }
        (Some(list), _) if list.is_empty() => {
            return Err(ctx.err(
                "targets",
                "the list of targets is empty",
                "give at least one [[targets]] entry",
            ))
        }
        (Some(list), _) => {
            let mut points = Vec::new();
            for (i, t) in list.iter().enumerate() {
                let f = |s: &str| format!("targets[{i}].{s}");
                if t.configuration_deg.is_some() {
                    return Err(ctx.err(
                        f("configuration_deg"),
                        "a [[targets]] entry is a point target",
                        "give `body` and `position`",
                    ));
                }
                let pos = t.position.ok_or_else(|| {
                    ctx.err(
                        f("position"),
                        "missing the target position",
                        "add `position = [x, y, z]` [m]",
                    )
                })?;
                let (k, p) =
                    point_of(&f("body"), &f("point"), &t.body, &t.point)?.ok_or_else(|| {
                        ctx.err(
                            f("body"),
                            "a position target needs the body that carries the point",
                            "add `body = \"NAME\"`",
                        )
                    })?;
                let position = Vector3::from(ctx.finite(f("position"), pos)?);
                let point = BodyPoint::new(&system, k, &p);
                let (base, reach, base_joint) = chain_reach(&system, &point);
                let dist = (position - base).norm();
                if !(dist.is_finite() && reach.is_finite()) || dist > reach * (1.0 + 1e-12) {
                    return Err(ctx.err(
                        f("position"),
                        format!(
                            "lies {} m from the base joint `{base_joint}`, farther than the chain to `{}` can reach: at most {} m",
                            if dist < 1e6 { distinct_digits(dist, reach).0 } else { num(dist) },
                            spec.bodies[k].name,
                            distinct_digits(dist, reach).1
                        ),
                        format!("move the target within {reach:.6} m of {:?} m", base.as_slice()),
                    ));
                }
                reach_of_target = Some(reach_of_target.map_or(reach, |r: f64| r.max(reach)));
                points.push((point, position));
            }
            Target::Points(points)
        }
    };
    let point = match point_of(
        "criterion.jerk_body",
        "criterion.jerk_point",
        &spec.criterion.jerk_body,
        &spec.criterion.jerk_point,
    )? {
        Some((k, p)) => Some(BodyPoint::new(&system, k, &p)),
        None => target.first_point().cloned(),
    };
    let mut criterion = criterion_from_spec(&ctx, &spec.criterion, point.as_ref())?;
    if criterion.terms.is_empty() {
        // Only muscle criteria: the torque problem keeps a zero-weight placeholder.
        criterion
            .terms
            .push((0.0, std::sync::Arc::new(crate::ocp::criteria::MinEffort)));
    }
    let mut path_constraints = Vec::new();
    // The scenario entry each PathConstraint comes from (a box gives up to three).
    let mut path_entry = Vec::new();
    for (i, c) in spec.path_constraints.iter().flatten().enumerate() {
        path_entry.resize(path_constraints.len(), i.saturating_sub(1));
        let f = |s: &str| format!("path_constraints[{i}].{s}");
        let (k, p) = point_of(&f("body"), &f("point"), &Some(c.body.clone()), &c.point)?
            .expect("a body name is given");
        let point = BodyPoint::new(&system, k, &p);
        match (c.normal, c.offset, c.lower, c.upper) {
            (Some(n), Some(o), None, None) => {
                let n = Vector3::from(ctx.finite(f("normal"), n)?);
                if n.norm() < 1e-12 {
                    return Err(ctx.err(
                        f("normal"),
                        "is the zero vector",
                        "give the half-space's normal",
                    ));
                }
                if !o.is_finite() {
                    return Err(ctx.err(
                        f("offset"),
                        format!("must be finite, got {}", num(o)),
                        "give the plane's offset [m]",
                    ));
                }
                let norm = n.norm();
                path_constraints.push(PathConstraint {
                    point,
                    direction: n / norm,
                    lower: o / norm,
                    upper: f64::INFINITY,
                });
            }
            (None, None, lo, hi) if lo.is_some() || hi.is_some() => {
                let lo = lo.unwrap_or([f64::NEG_INFINITY; 3]);
                let hi = hi.unwrap_or([f64::INFINITY; 3]);
                for a in 0..3 {
                    if lo[a].is_nan()
                        || hi[a].is_nan()
                        || lo[a] > hi[a]
                        || lo[a] == f64::INFINITY
                        || hi[a] == f64::NEG_INFINITY
                    {
                        return Err(ctx.err(
                            f("lower"),
                            format!(
                                "component {a}: lower {} and upper {} do not bound a box",
                                num(lo[a]),
                                num(hi[a])
                            ),
                            "give lower <= upper per component",
                        ));
                    }
                    if lo[a].is_finite() || hi[a].is_finite() {
                        let mut e = Vector3::zeros();
                        e[a] = 1.0;
                        path_constraints.push(PathConstraint {
                            point: point.clone(),
                            direction: e,
                            lower: lo[a],
                            upper: hi[a],
                        });
                    }
                }
            }
            _ => {
                return Err(ctx.err(
                    format!("path_constraints[{i}]"),
                    "needs either `normal` and `offset` (a half-space) or `lower`/`upper` (a box)",
                    "give one of the two forms",
                ))
            }
        }
    }
    path_entry.resize(
        path_constraints.len(),
        spec.path_constraints
            .iter()
            .flatten()
            .count()
            .saturating_sub(1),
    );
    let options = solve_options(&ctx, &spec.solver)?;
    let problem = OptimalControlProblem {
        system,
        duration: spec.time.duration,
        intervals: spec.time.intervals,
        initial: InitialConfiguration {
            u: initial,
            free: spec.boundary.initial_free,
        },
        initial_momentum,
        final_momentum,
        target,
        joint_bounds: lower.into_iter().zip(upper).collect(),
        torque_bounds: tlo.into_iter().zip(thi).collect(),
        criterion,
        path_constraints,
        max_step,
        custom_constraints: Vec::new(),
    };
    check_initial_path(&ctx, &problem, &path_entry)?;
    problem
        .validate()
        .map_err(|e| ctx.err("scenario", &e, "correct the field the message names"))?;
    if let Some(reach) = reach_of_target {
        let r = reachability(&problem);
        if !r.reachable {
            return Err(ctx.err(
                if spec.targets.is_some() { "targets" } else { "target.position" },
                format!(
                    "cannot be reached within the joint bounds: inverse kinematics gets no closer than {:.3e} m (at u = {:?} deg; the chain's reach is {reach:.6} m)",
                    r.distance,
                    r.degrees()
                ),
                "move the target, or widen the joints' `bounds_deg`",
            ));
        }
    }
    let muscles = super::muscles::convert_muscles(file, &spec, &problem, &dof_names)?;
    if options.transcription == crate::ocp::solve::TranscriptionKind::Multipliers {
        let why = if muscles.is_some() {
            Some("the multiplier transcription takes torque-driven problems only".to_string())
        } else {
            crate::ocp::multipliers::refusal(&problem)
        };
        if let Some(why) = why {
            return Err(ctx.err(
                "solver.transcription",
                why,
                "use transcription = \"reduced\" (the multiplier one serves revolute, universal and fixed joints, point targets, revolute bounds and the criteria of the torques; docs/scale.md)",
            ));
        }
    }
    let mut scenario = Scenario {
        muscles,
        name: spec.name.clone().unwrap_or_else(|| {
            std::path::Path::new(file)
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_default()
        }),
        description: spec.description.clone().unwrap_or_default(),
        file: file.to_string(),
        problem,
        dof_names,
        options,
        point,
        spec,
        report: Default::default(),
    };
    scenario.report = super::report::report_settings(&scenario)?;
    Ok(scenario)
}

/// A fixed initial posture must satisfy every path constraint (the rows hold at n = 1..N,
/// and at n = 0 only when u_0 is free): the error names the scenario entry.
fn check_initial_path(
    ctx: &Ctx,
    problem: &OptimalControlProblem,
    entry: &[usize],
) -> Result<(), ScenarioError> {
    if problem.initial.free {
        return Ok(());
    }
    let q0 = problem.system.configuration_of(&problem.initial.u);
    for (k, c) in problem.path_constraints.iter().enumerate() {
        let v = c.direction.dot(&c.point.position(&q0));
        let tol = crate::ocp::problem::PATH_TOLERANCE;
        if v < c.lower - tol || v > c.upper + tol {
            return Err(ctx.err(
                format!("path_constraints[{}]", entry[k]),
                format!(
                    "the initial posture violates it: along {:?} the point is at {} m, outside [{}, {}] m (the constraint holds at every node n = 1..N; a fixed initial posture must satisfy it itself)",
                    c.direction.as_slice(),
                    num(v),
                    num(c.lower),
                    num(c.upper)
                ),
                "move the constraint, change the joints' `initial_deg`, or free the initial posture (`boundary.initial_free = true`, which applies the constraint at n = 0 too)",
            ));
        }
    }
    Ok(())
}

/// A number for a message: plain when moderate, in scientific notation when huge or tiny.
/// Refuses the fields a joint's type does not use (an `axis` on a spherical joint, a
/// `second_axis` on a revolute one, angle bounds on a fixed one), which would otherwise
/// be silently ignored.
fn check_applicable(ctx: &Ctx, j: usize, js: &JointSpec, dofs: usize) -> Result<(), ScenarioError> {
    let axes = match js.kind.as_str() {
        "revolute" => 1,
        "universal" => 2,
        _ => 0,
    };
    let given = [
        ("axis", js.axis.is_some() && axes < 1),
        ("second_axis", js.second_axis.is_some() && axes < 2),
        ("dof_names", js.dof_names.is_some() && dofs == 0),
        ("bounds_deg", js.bounds_deg.is_some() && dofs == 0),
        ("torque_bounds", js.torque_bounds.is_some() && dofs == 0),
        ("initial_deg", js.initial_deg.is_some() && dofs == 0),
        ("stiffness", js.stiffness.is_some() && dofs == 0),
        ("damping", js.damping.is_some() && dofs == 0),
        ("rest_deg", js.rest_deg.is_some() && dofs == 0),
    ];
    match given.iter().find(|(_, bad)| *bad) {
        Some((name, _)) => Err(ctx.err(
            format!("joints[{j}].{name}"),
            format!("a {} joint has no use for `{name}`", js.kind),
            format!(
                "remove `{name}`, or change the joint's type (axis: revolute and universal; second_axis: universal; angle fields: any type but fixed)"
            ),
        )),
        None => Ok(()),
    }
}

/// `a` and `b` with 6 decimals, or with as many more as it takes to tell them apart
/// (up to 17 significant digits): a target 1e-11 m beyond a reach of 0.0922 m reads
/// `0.09220000001` against `0.09220000000`.
pub fn distinct_digits(a: f64, b: f64) -> (String, String) {
    for decimals in 6..=17 {
        let (x, y) = (format!("{a:.decimals$}"), format!("{b:.decimals$}"));
        if x != y || decimals == 17 {
            return (x, y);
        }
    }
    unreachable!("the loop returns at 17 decimals")
}

fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e9).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

fn nums(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|&x| num(x)).collect();
    format!("[{}]", parts.join(", "))
}

/// Largest N a scenario may ask for.
pub const MAX_INTERVALS: usize = 1_000_000;

fn check_bounds(
    ctx: &Ctx,
    field: String,
    lo: f64,
    hi: f64,
    unit: &str,
) -> Result<(), ScenarioError> {
    let fix =
        format!("give [lower, upper] {unit} with lower <= upper (-inf and inf mean unbounded)");
    if lo.is_nan() || hi.is_nan() {
        Err(ctx.err(
            field,
            format!("bounds [{}, {}] hold nan", num(lo), num(hi)),
            fix,
        ))
    } else if lo > hi {
        Err(ctx.err(field, format!("lower {} > upper {}", num(lo), num(hi)), fix))
    } else if lo == f64::INFINITY || hi == f64::NEG_INFINITY {
        Err(ctx.err(
            field,
            format!("bounds [{}, {}] admit no value", num(lo), num(hi)),
            fix,
        ))
    } else {
        Ok(())
    }
}

/// Every body hangs from exactly one joint, and following the parents always ends at the
/// base (checked here to name the offending field; [`MultibodySystem::new`] checks it too).
fn check_tree(ctx: &Ctx, spec: &ScenarioFile, joints: &[Joint]) -> Result<(), ScenarioError> {
    let nb = spec.bodies.len();
    let mut joint_of = vec![usize::MAX; nb];
    for (j, joint) in joints.iter().enumerate() {
        let k = joint.child;
        if joint_of[k] != usize::MAX {
            return Err(ctx.err(
                format!("joints[{j}].child"),
                format!(
                    "body `{}` is already the child of joint `{}`",
                    spec.bodies[k].name, joints[joint_of[k]].name
                ),
                "every body hangs from exactly one joint: name another child",
            ));
        }
        joint_of[k] = j;
    }
    if let Some(k) = joint_of.iter().position(|&j| j == usize::MAX) {
        let name = &spec.bodies[k].name;
        return Err(ctx.err(
            format!("bodies[{k}].name"),
            format!("body `{name}` is attached by no joint"),
            format!("add a [[joints]] entry with `child = \"{name}\"`"),
        ));
    }
    for j in 0..joints.len() {
        let mut current = j;
        for _ in 0..joints.len() {
            match joints[current].parent {
                None => break,
                Some(p) => current = joint_of[p],
            }
            if current == j {
                return Err(ctx.err(
                    format!("joints[{j}].parent"),
                    format!(
                        "the joints form a cycle through body `{}`: joint `{}` hangs from a body that hangs from it",
                        spec.bodies[joints[j].child].name, joints[j].name
                    ),
                    "make every chain of parents end at `base`",
                ));
            }
        }
    }
    Ok(())
}

/// The base joint of the chain that carries `point`, its position in the world, and the
/// chain's reach: the sum of the distances from the base joint along the chain (joint to
/// joint) to the point, an upper bound of how far from the base joint the point can get.
/// (Distances between points of one rigid body do not depend on the configuration, so
/// they are measured at u = 0.)
pub fn chain_reach(system: &MultibodySystem, point: &BodyPoint) -> (Vector3<f64>, f64, String) {
    let q = system.configuration_of(&vec![0.0; system.dofs()]);
    let joints = system.joints();
    let world = |body: usize, p: &Vector3<f64>| BodyPoint::new(system, body, p).position(&q);
    let (mut k, mut x, mut reach) = (point.body, point.position(&q), 0.0);
    for _ in 0..=joints.len() {
        let Some(joint) = joints.iter().find(|j| j.child == k) else {
            break;
        };
        let at = world(k, &joint.child_point);
        reach += (x - at).norm();
        match joint.parent {
            None => return (at, reach, joint.name.clone()),
            Some(parent) => {
                k = parent;
                x = at;
            }
        }
    }
    (Vector3::zeros(), f64::INFINITY, String::new())
}

/// Whether a point target can be reached within the joint bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct Reachability {
    /// The closest posture inverse kinematics found \[rad\].
    pub posture: Vec<f64>,
    /// Its remaining distance to the target \[m\].
    pub distance: f64,
    /// The distance accepted as reached \[m\].
    pub tolerance: f64,
    /// Whether `distance <= tolerance`.
    pub reachable: bool,
}

impl Reachability {
    /// The posture in degrees, rounded to 1e-3 deg.
    pub fn degrees(&self) -> Vec<f64> {
        self.posture
            .iter()
            .map(|v| (v.to_degrees() * 1e3).round() / 1e3)
            .collect()
    }
}

/// Inverse kinematics within the joint bounds, from the initial configuration and from
/// the middle of the bounds; the closer result counts. Problems without a point target
/// are reachable.
pub fn reachability(problem: &OptimalControlProblem) -> Reachability {
    if problem.target.points().is_empty() {
        let (posture, _) = inverse_kinematics(problem, &problem.initial.u);
        return Reachability {
            posture,
            distance: 0.0,
            tolerance: 0.0,
            reachable: true,
        };
    }
    let mid: Vec<f64> = problem
        .joint_bounds
        .iter()
        .zip(&problem.initial.u)
        .map(|(&(lo, hi), &u)| {
            if lo.is_finite() && hi.is_finite() {
                0.5 * (lo + hi)
            } else {
                u
            }
        })
        .collect();
    let mut best = inverse_kinematics(problem, &problem.initial.u);
    if best.1.is_nan() || best.1 > REACH_TOLERANCE {
        let other = inverse_kinematics(problem, &mid);
        if other.1 < best.1 || best.1.is_nan() {
            best = other;
        }
    }
    Reachability {
        reachable: best.1 <= REACH_TOLERANCE,
        posture: best.0,
        distance: best.1,
        tolerance: REACH_TOLERANCE,
    }
}

/// The distance \[m\] inverse kinematics must reach for a target to count as reachable.
pub const REACH_TOLERANCE: f64 = 1e-9;

fn criterion_from_spec(
    ctx: &Ctx,
    c: &CriterionSpec,
    point: Option<&BodyPoint>,
) -> Result<Criterion, ScenarioError> {
    let term = |field: String, name: &str| {
        criterion_by_name(name, point).ok_or_else(|| {
            if CRITERION_NAMES.contains(&name) {
                ctx.err(
                    field,
                    format!("`{name}` needs a body point, and the scenario has none"),
                    "give [target] with `body` and `position`, or `criterion.jerk_body`",
                )
            } else {
                ctx.err(
                    field,
                    format!("`{name}` is not a criterion"),
                    format!("use one of {CRITERION_NAMES:?}"),
                )
            }
        })
    };
    match (&c.name, &c.terms) {
        (Some(n), None) if super::muscles::is_muscle_criterion(n) => {
            Ok(Criterion { terms: Vec::new() })
        }
        (Some(n), None) => Ok(Criterion::single(term("criterion.name".into(), n)?)),
        (None, Some(terms)) if !terms.is_empty() => {
            let mut out = Vec::new();
            for (i, t) in terms.iter().enumerate() {
                let w = t.weight.unwrap_or(1.0);
                if !(w.is_finite() && w >= 0.0) {
                    return Err(ctx.err(
                        format!("criterion.terms[{i}].weight"),
                        format!("must be finite and >= 0, got {}", num(w)),
                        "give a finite weight >= 0",
                    ));
                }
                if super::muscles::is_muscle_criterion(&t.name) {
                    continue;
                }
                out.push((w, term(format!("criterion.terms[{i}].name"), &t.name)?));
            }
            let muscle_terms = terms
                .iter()
                .any(|t| super::muscles::is_muscle_criterion(&t.name));
            if !muscle_terms && out.iter().all(|(w, _)| *w == 0.0) {
                return Err(ctx.err(
                    "criterion.terms",
                    "every weight is zero, so there is nothing to minimise",
                    "give at least one term a positive weight",
                ));
            }
            Ok(Criterion { terms: out })
        }
        (Some(_), Some(_)) => Err(ctx.err(
            "criterion.terms",
            "the criterion has both `name` and `terms`",
            "give either `name` or `terms`",
        )),
        _ => Err(ctx.err(
            "criterion",
            "the criterion has neither `name` nor a nonempty `terms` list",
            format!("add `name = \"min_effort\"` (one of {CRITERION_NAMES:?}) or `terms`"),
        )),
    }
}

fn solve_options(ctx: &Ctx, s: &SolverSpec) -> Result<SolveOptions, ScenarioError> {
    let mut options = SolveOptions::default();
    match s.transcription.as_deref() {
        None | Some("reduced") => {}
        Some("redundant") => {
            options.transcription = crate::ocp::solve::TranscriptionKind::Redundant
        }
        Some("multipliers") => {
            options.transcription = crate::ocp::solve::TranscriptionKind::Multipliers
        }
        Some(other) => {
            return Err(ctx.err(
                "solver.transcription",
                format!("`{other}` is not a transcription"),
                "use \"reduced\", \"redundant\" or \"multipliers\"",
            ))
        }
    }
    if let Some(t) = s.tol {
        options.settings.tol = ctx.positive("solver.tol".into(), t)?;
    }
    if let Some(m) = s.max_iter {
        if m > i32::MAX as usize {
            return Err(ctx.err(
                "solver.max_iter",
                format!("{m} is too large"),
                format!("give at most {}", i32::MAX),
            ));
        }
        options.settings.max_iter = m;
    }
    if let Some(p) = s.print_level {
        if !(0..=12).contains(&p) {
            return Err(ctx.err(
                "solver.print_level",
                format!("must be 0..12, got {p}"),
                "give an integer from 0 (silent) to 12",
            ));
        }
        options.settings.print_level = p;
    }
    if let Some(k) = s.starts {
        if k == 0 || k > 10_000 {
            return Err(ctx.err(
                "solver.starts",
                format!("must be 1..10000, got {k}"),
                "give 1 to 10000 starts",
            ));
        }
        options.starts = k;
    }
    if let Some(seed) = s.seed {
        options.seed = seed;
    }
    if let Some(ls) = &s.linear_solver {
        ctx.linear_solver("solver.linear_solver", ls)?;
        options.settings.linear_solver = Some(ls.clone());
    }
    let mut given = Vec::new();
    for (name, value) in &s.options {
        let field = format!("solver.options.{name}");
        let dedicated = match name.as_str() {
            "tol" => s.tol.is_some(),
            "max_iter" => s.max_iter.is_some(),
            "print_level" => s.print_level.is_some(),
            "linear_solver" => s.linear_solver.is_some(),
            _ => false,
        };
        if matches!(name.as_str(), "output_file" | "option_file_name") {
            return Err(ctx.err(
                field,
                "makes Ipopt write or read a file of its own, outside dmocc's output folder"
                    .to_string(),
                "leave it out: dmocc writes Ipopt's iteration history into solution.json, and every option goes into [solver.options]",
            ));
        }
        if let (true, toml::Value::String(ls)) = (name == "linear_solver", value) {
            ctx.linear_solver(&field, ls)?;
        }
        if dedicated {
            return Err(ctx.err(
                field,
                format!("conflicts with `solver.{name}`, which is also given"),
                format!("give `{name}` once: remove it from [solver.options] or from [solver]"),
            ));
        }
        let v = match value {
            toml::Value::String(s) => OptionValue::Str(s.clone()),
            toml::Value::Float(x) if x.is_finite() => OptionValue::Num(*x),
            toml::Value::Float(x) => {
                return Err(ctx.err(
                    field,
                    format!("must be a finite number, got {}", num(*x)),
                    "give a finite number",
                ))
            }
            toml::Value::Integer(i) => OptionValue::Int(i32::try_from(*i).map_err(|_| {
                ctx.err(
                    field.clone(),
                    format!("integer {i} is out of range"),
                    "give an integer that fits in 32 bits",
                )
            })?),
            other => {
                return Err(ctx.err(
                    field,
                    format!("must be a string or a number, got {other}"),
                    "give a string or a number, as Ipopt's option expects",
                ))
            }
        };
        given.push((name.clone(), v));
    }
    // Ipopt itself decides which names, types and ranges it takes.
    let taken = if given.is_empty() {
        given
    } else {
        super::probe::probe_options(&given).map_err(|e| {
            let (name, said) = match &e {
                crate::ipopt::Error::InvalidOption { name, reason, .. } => {
                    (name.clone(), !reason.is_empty())
                }
                _ => (String::new(), false),
            };
            ctx.err(
                format!("solver.options.{name}").trim_end_matches('.'),
                if said {
                    e.to_string()
                } else {
                    format!("{e}: Ipopt 3.11 has no option of this name, or it takes another type or range")
                },
                "correct the name, or give a value of the type and range Ipopt's documentation lists for it (https://coin-or.github.io/Ipopt/OPTIONS.html)",
            )
        })?
    };
    for (name, v) in taken {
        options.settings = options.settings.with_option(name, v);
    }
    options
        .settings
        .validate()
        .map_err(|e| ctx.err("solver", e, "correct the Ipopt setting the message names"))?;
    Ok(options)
}

/// `[time] max_step_deg`: degrees (0 < Delta <= 180), `"off"`, or the default.
fn step_bound(
    ctx: &Ctx<'_>,
    spec: &Option<crate::scenario::schema::StepBoundSpec>,
) -> Result<Option<f64>, ScenarioError> {
    use crate::scenario::schema::StepBoundSpec;
    let fix = "give a number of degrees in (0, 180], or \"off\" to solve without a per-step bound";
    match spec {
        None => Ok(Some(crate::ocp::problem::DEFAULT_MAX_STEP_DEG.to_radians())),
        Some(StepBoundSpec::Keyword(k)) if k == "off" => Ok(None),
        Some(StepBoundSpec::Keyword(k)) => {
            Err(ctx.err("time.max_step_deg", format!("unknown keyword {k:?}"), fix))
        }
        Some(StepBoundSpec::Degrees(v)) if v.is_finite() && *v > 0.0 && *v <= 180.0 => {
            Ok(Some(v.to_radians()))
        }
        Some(StepBoundSpec::Degrees(v)) => {
            Err(ctx.err("time.max_step_deg", format!("{v} deg is out of range"), fix))
        }
    }
}

/// Refuses an NLP whose estimated Jacobian exceeds [`super::limits::MAX_JACOBIAN_NONZEROS`]
/// (before the transcription allocates it), naming `time.intervals` when fewer intervals
/// would do and `joints` otherwise.
fn nlp_size(ctx: &Ctx, system: &MultibodySystem, n: usize) -> Result<(), ScenarioError> {
    use super::limits::{coupled_pairs, jacobian_estimate, MAX_JACOBIAN_NONZEROS};
    let estimate = jacobian_estimate(system, n);
    if estimate <= MAX_JACOBIAN_NONZEROS {
        return Ok(());
    }
    let message = format!(
        "N = {n} intervals with {} degrees of freedom give about {estimate:.2e} Jacobian non-zeros, more than the limit {MAX_JACOBIAN_NONZEROS:.0e} (4 N c with c = {:.3e} coupled coordinate pairs per node: a chain couples every joint with every other)",
        system.dofs(),
        coupled_pairs(system)
    );
    let largest = (MAX_JACOBIAN_NONZEROS / jacobian_estimate(system, 1)).floor() as usize;
    if largest >= 4 {
        Err(ctx.err(
            "time.intervals",
            message,
            format!("use at most {largest} intervals for this model (docs/scale.md)"),
        ))
    } else {
        Err(ctx.err(
            "joints",
            message,
            "use fewer bodies or a shallower tree (docs/scale.md)",
        ))
    }
}
