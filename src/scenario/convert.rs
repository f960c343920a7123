//! From a parsed scenario file to the model: bodies, joints, system, problem, settings.
//! Every check of physical and logical sense lives here.
use super::error::ScenarioError;
use super::schema::*;
use crate::ipopt::OptionValue;
use crate::mechanics::{
    BodyPoint, Joint, JointKind, JointSprings, MassProperties, Matter, MultibodySystem, RigidBody,
    Shape,
};
use crate::ocp::criteria::{criterion_by_name, Criterion, CRITERION_NAMES};
use crate::ocp::solve::SolveOptions;
use crate::ocp::{InitialConfiguration, OptimalControlProblem, Target};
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
}

struct Ctx<'a> {
    file: &'a str,
}

impl Ctx<'_> {
    fn err(&self, field: impl Into<String>, message: impl Into<String>) -> ScenarioError {
        ScenarioError::Invalid {
            file: self.file.to_string(),
            field: field.into(),
            message: message.into(),
        }
    }

    fn positive(&self, field: String, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(field, format!("must be a positive finite number, got {v}")))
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
            Err(self.err(field, format!("must hold finite numbers, got {v:?}")))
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
            format!("has {} entries, the joint has {dofs} degrees of freedom: give one per degree of freedom", v.len()),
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
            return Err(ctx.err(f("density"), "give either `density` or `mass`, not both"))
        }
        (None, None) => {
            return Err(ctx.err(
                f("density"),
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
                    f("mass"),
                    "a `given` shape needs the body's `mass`, not a density",
                ));
            };
            let c = Vector3::from(ctx.finite(f("shape.centre_of_mass"), *centre_of_mass)?);
            let j = Matrix3::from_fn(|r, s| inertia[r][s]);
            let props = MassProperties::given(m, c, j)
                .map_err(|e| ctx.err(f("shape.inertia"), e.to_string()))?;
            let body = RigidBody::from_mass_properties(&b.name, &props)
                .map_err(|e| ctx.err(f("shape.inertia"), e.to_string()))?;
            let end = match distal_end {
                Some(e) => Vector3::from(ctx.finite(f("shape.distal_end"), *e)?),
                None => c,
            };
            return Ok((body, end));
        }
    };
    let body = RigidBody::from_shape(&b.name, shape.clone(), matter)
        .map_err(|e| ctx.err(f("shape"), e.to_string()))?;
    Ok((body, shape.distal_end()))
}

/// Builds the scenario from its parsed file.
pub fn convert(spec: ScenarioFile, file: &str) -> Result<Scenario, ScenarioError> {
    let ctx = Ctx { file };
    if spec.bodies.is_empty() {
        return Err(ctx.err("bodies", "the scenario needs at least one [[bodies]] entry"));
    }
    let mut bodies = Vec::new();
    let mut ends = Vec::new();
    for (k, b) in spec.bodies.iter().enumerate() {
        if spec.bodies[..k].iter().any(|o| o.name == b.name) || b.name == "base" {
            return Err(ctx.err(format!("bodies[{k}].name"), format!("`{}` is used twice or is the reserved name `base`: give every body its own name", b.name)));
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
                ctx.err(field, format!("names the body `{name}`, which does not exist; bodies are {known:?} (or `base`)"))
            })
    };
    let mut joints = Vec::new();
    let mut dof_names = Vec::new();
    let (mut lower, mut upper, mut tlo, mut thi, mut initial) =
        (vec![], vec![], vec![], vec![], vec![]);
    let (mut stiffness, mut damping, mut rest) = (vec![], vec![], vec![]);
    for (j, js) in spec.joints.iter().enumerate() {
        let f = |s: &str| format!("joints[{j}].{s}");
        if spec.joints[..j].iter().any(|o| o.name == js.name) {
            return Err(ctx.err(
                f("name"),
                format!("`{}` is used twice: give every joint its own name", js.name),
            ));
        }
        let parent = body_index(f("parent"), &js.parent)?;
        let child = body_index(f("child"), &js.child)?
            .ok_or_else(|| ctx.err(f("child"), "the base cannot be a child: name a body"))?;
        let axis = |field: &str, a: Option<[f64; 3]>| -> Result<Vector3<f64>, ScenarioError> {
            let a = a.ok_or_else(|| {
                ctx.err(
                    f(field),
                    format!("a {} joint needs `{field}` = [x, y, z]", js.kind),
                )
            })?;
            let v = Vector3::from(ctx.finite(f(field), a)?);
            if v.norm() < 1e-12 {
                return Err(ctx.err(f(field), "must be a nonzero vector"));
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
            other => {
                return Err(ctx.err(
                    f("type"),
                    format!(
                    "`{other}` is not a joint type: use revolute, universal, spherical or fixed"
                ),
                ))
            }
        };
        let dofs = kind.dofs();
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
                        "has {} names, the joint has {dofs} degrees of freedom",
                        n.len()
                    ),
                ))
            }
            None if dofs == 1 => vec![js.name.clone()],
            None => (1..=dofs).map(|i| format!("{}_{i}", js.name)).collect(),
        };
        dof_names.extend(names);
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
        for i in 0..dofs {
            let [lo, hi] = bounds[i];
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(ctx.err(
                    f("bounds_deg"),
                    format!("lower {lo} > upper {hi}: give [lower, upper]"),
                ));
            }
            let [a, b] = torques[i];
            if a.is_nan() || b.is_nan() || a > b {
                return Err(ctx.err(
                    f("torque_bounds"),
                    format!("lower {a} > upper {b}: give [lower, upper]"),
                ));
            }
            if !init[i].is_finite() || init[i] < lo || init[i] > hi {
                return Err(ctx.err(
                    f("initial_deg"),
                    format!(
                        "initial angle {} deg lies outside the bounds [{lo}, {hi}] deg",
                        init[i]
                    ),
                ));
            }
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
                            "must be a finite number{}, got {x}",
                            if deg { "" } else { " >= 0" }
                        ),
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
    let mut system = MultibodySystem::new(bodies, joints, gravity)
        .map_err(|e| ctx.err("joints", e.to_string()))?;
    if stiffness.iter().chain(&damping).any(|&x| x != 0.0) {
        system = system
            .with_springs(JointSprings {
                stiffness,
                damping,
                rest,
            })
            .map_err(|e| ctx.err("joints", e.to_string()))?;
    }
    let d = system.dofs();
    if d == 0 {
        return Err(ctx.err(
            "joints",
            "the system has no degree of freedom: every joint is fixed",
        ));
    }
    ctx.positive("time.duration".into(), spec.time.duration)?;
    if spec.time.intervals < 4 {
        return Err(ctx.err(
            "time.intervals",
            format!("N = {} is too small: use at least 4", spec.time.intervals),
        ));
    }
    if spec.time.intervals > 1_000_000 {
        return Err(ctx.err(
            "time.intervals",
            format!(
                "N = {} is too large: use at most 1000000",
                spec.time.intervals
            ),
        ));
    }
    let momentum = |field: &str,
                    m: &Option<MomentumSpec>|
     -> Result<Option<Vec<f64>>, ScenarioError> {
        match m {
            None => Ok(Some(vec![0.0; d])),
            Some(MomentumSpec::Keyword(k)) if k == "rest" => Ok(Some(vec![0.0; d])),
            Some(MomentumSpec::Keyword(k)) if k == "free" => Ok(None),
            Some(MomentumSpec::Keyword(k)) => Err(ctx.err(
                field,
                format!("`{k}` is not a momentum: use \"rest\", \"free\" or {d} numbers"),
            )),
            Some(MomentumSpec::Values(v)) if v.len() == d && v.iter().all(|x| x.is_finite()) => {
                Ok(Some(v.clone()))
            }
            Some(MomentumSpec::Values(v)) => {
                Err(ctx.err(field, format!("needs {d} finite numbers, got {v:?}")))
            }
        }
    };
    let initial_momentum = momentum("boundary.initial_momentum", &spec.boundary.initial_momentum)?;
    let final_momentum = momentum("boundary.final_momentum", &spec.boundary.final_momentum)?;
    let point_of = |field: &str,
                    body: &Option<String>,
                    point: &Option<[f64; 3]>|
     -> Result<Option<BodyPoint>, ScenarioError> {
        let Some(name) = body else { return Ok(None) };
        let k = body_index(format!("{field}.body"), name)?
            .ok_or_else(|| ctx.err(format!("{field}.body"), "name a body, not the base"))?;
        let p = match point {
            Some(p) => Vector3::from(ctx.finite(format!("{field}.point"), *p)?),
            None => ends[k],
        };
        Ok(Some(BodyPoint::new(&system, k, &p)))
    };
    let target = match &spec.target {
        None => Target::None,
        Some(t) => match (&t.configuration_deg, &t.position) {
            (Some(c), None) => {
                if c.len() != d || !c.iter().all(|x| x.is_finite()) {
                    return Err(ctx.err(
                        "target.configuration_deg",
                        format!("needs {d} finite angles"),
                    ));
                }
                Target::Configuration(c.iter().map(|x| x.to_radians()).collect())
            }
            (None, Some(pos)) => {
                let point = point_of("target", &t.body, &t.point)?.ok_or_else(|| {
                    ctx.err(
                        "target.body",
                        "a position target needs the `body` that carries the point",
                    )
                })?;
                Target::Point {
                    point,
                    position: Vector3::from(ctx.finite("target.position".into(), *pos)?),
                }
            }
            _ => {
                return Err(ctx.err(
                    "target",
                    "give either `position` (with `body`) or `configuration_deg`",
                ))
            }
        },
    };
    let point = match point_of(
        "criterion.jerk",
        &spec.criterion.jerk_body,
        &spec.criterion.jerk_point,
    )? {
        Some(p) => Some(p),
        None => match &target {
            Target::Point { point, .. } => Some(point.clone()),
            _ => None,
        },
    };
    let criterion = criterion_from_spec(&ctx, &spec.criterion, point.as_ref())?;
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
    };
    problem
        .validate()
        .map_err(|e| ctx.err("scenario", e.to_string()))?;
    Ok(Scenario {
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
    })
}

fn criterion_from_spec(
    ctx: &Ctx,
    c: &CriterionSpec,
    point: Option<&BodyPoint>,
) -> Result<Criterion, ScenarioError> {
    let term = |field: String, name: &str| {
        criterion_by_name(name, point).ok_or_else(|| {
            if CRITERION_NAMES.contains(&name) {
                ctx.err(field, format!("`{name}` needs a body point: give [target] with `body` and `position`, or criterion.jerk_body"))
            } else {
                ctx.err(field, format!("`{name}` is not a criterion: use one of {CRITERION_NAMES:?}"))
            }
        })
    };
    match (&c.name, &c.terms) {
        (Some(n), None) => Ok(Criterion::single(term("criterion.name".into(), n)?)),
        (None, Some(terms)) if !terms.is_empty() => {
            let mut out = Vec::new();
            for (i, t) in terms.iter().enumerate() {
                let w = t.weight.unwrap_or(1.0);
                if !(w.is_finite() && w >= 0.0) {
                    return Err(ctx.err(
                        format!("criterion.terms[{i}].weight"),
                        format!("must be finite and >= 0, got {w}"),
                    ));
                }
                out.push((w, term(format!("criterion.terms[{i}].name"), &t.name)?));
            }
            Ok(Criterion { terms: out })
        }
        _ => Err(ctx.err("criterion", "give either `name` or a nonempty `terms` list")),
    }
}

fn solve_options(ctx: &Ctx, s: &SolverSpec) -> Result<SolveOptions, ScenarioError> {
    let mut options = SolveOptions::default();
    if let Some(t) = s.tol {
        options.settings.tol = ctx.positive("solver.tol".into(), t)?;
    }
    if let Some(m) = s.max_iter {
        options.settings.max_iter = m;
    }
    if let Some(p) = s.print_level {
        if !(0..=12).contains(&p) {
            return Err(ctx.err("solver.print_level", format!("must be 0..12, got {p}")));
        }
        options.settings.print_level = p;
    }
    if let Some(k) = s.starts {
        if k == 0 || k > 10_000 {
            return Err(ctx.err("solver.starts", format!("must be 1..10000, got {k}")));
        }
        options.starts = k;
    }
    if let Some(seed) = s.seed {
        options.seed = seed;
    }
    for (name, value) in &s.options {
        let v =
            match value {
                toml::Value::String(s) => OptionValue::Str(s.clone()),
                toml::Value::Float(x) => OptionValue::Num(*x),
                toml::Value::Integer(i) => OptionValue::Int(i32::try_from(*i).map_err(|_| {
                    ctx.err(format!("solver.options.{name}"), "integer out of range")
                })?),
                other => {
                    return Err(ctx.err(
                        format!("solver.options.{name}"),
                        format!("must be a string or a number, got {other}"),
                    ))
                }
            };
        options.settings = options.settings.with_option(name, v);
    }
    options
        .settings
        .validate()
        .map_err(|e| ctx.err("solver", e.to_string()))?;
    Ok(options)
}
