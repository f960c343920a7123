//! Muscles in scenario files: `[[muscles]]`, `[activation]`, `[reserves]` and the muscle
//! criteria, checked and converted into a [`MuscleDrivenProblem`].
//!
//! ```toml
//! [[muscles]]
//! name = "FDP"
//! max_isometric_force = 197.3        # F_max [N]
//! optimal_fibre_length = 0.0749      # l_opt [m]
//! pennation_angle = 0.1222           # alpha0 [rad]
//! moment_arms = { mcp = 0.0101, pip = 0.0098, dip = 0.0065 }   # [m], by coordinate name
//! # or instead: length_polynomial = [{ coefficient = 0.07 }, { coefficient = -0.01, exponents = { mcp = 1 } }]
//! ```
use super::error::ScenarioError;
use super::schema::ScenarioFile;
use crate::actuation::{ActivationDynamics, Monomial, MusclePath, MuscleSet, MuscleTendonUnit};
use crate::ocp::muscle_driven::{MuscleDrivenProblem, MuscleQuantity, MuscleTerm, Reserves};
use crate::ocp::OptimalControlProblem;
use serde::Deserialize;
use std::collections::BTreeMap;

/// The names of the muscle criteria.
pub const MUSCLE_CRITERIA: [&str; 2] = ["min_excitation", "min_activation"];

/// Whether `name` is a muscle criterion.
pub fn is_muscle_criterion(name: &str) -> bool {
    MUSCLE_CRITERIA.contains(&name)
}

/// One muscle-tendon unit with a rigid tendon.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleSpec {
    /// Unique name.
    pub name: String,
    /// F_max \[N\].
    pub max_isometric_force: f64,
    /// l_opt \[m\].
    pub optimal_fibre_length: f64,
    /// alpha0 \[rad\] (default 0).
    pub pennation_angle: Option<f64>,
    /// v_max \[m/s\] (default 10 l_opt per second).
    pub max_contraction_velocity: Option<f64>,
    /// Fibre damping beta (default 0.01).
    pub fibre_damping: Option<f64>,
    /// The coordinates the muscle crosses (default: those with a moment arm or a monomial).
    pub crosses: Option<Vec<String>>,
    /// Constant moment arms \[m\] by coordinate name (positive: flexor); every fibre is at its
    /// optimal length at u = 0.
    pub moment_arms: Option<BTreeMap<String, f64>>,
    /// Or: l_MT(u) - l_ts \[m\] as a polynomial in the coordinates \[rad\].
    pub length_polynomial: Option<Vec<MonomialSpec>>,
}

/// One monomial of a length polynomial.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonomialSpec {
    /// The coefficient.
    pub coefficient: f64,
    /// Exponents by coordinate name (default: none, a constant).
    #[serde(default)]
    pub exponents: BTreeMap<String, u32>,
}

/// `[activation]`: activation dynamics and bounds.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActivationSpec {
    /// tau_a \[s\] (default 0.015).
    pub activation_time: Option<f64>,
    /// tau_d \[s\] (default 0.060).
    pub deactivation_time: Option<f64>,
    /// b (default 10).
    pub smoothness: Option<f64>,
    /// Bounds of the excitations (default [0.01, 1]).
    pub excitation_bounds: Option<[f64; 2]>,
    /// Bounds of the activations (default [0.01, 1]).
    pub activation_bounds: Option<[f64; 2]>,
}

/// `[reserves]`: reserve torques at every coordinate.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReservesSpec {
    /// |rho| <= bound \[N m\].
    pub bound: f64,
    /// Penalty weight w of w dt sum |rho|^2.
    pub weight: f64,
}

fn err(
    file: &str,
    field: impl Into<String>,
    message: impl std::fmt::Display,
    fix: impl std::fmt::Display,
) -> ScenarioError {
    ScenarioError::invalid(file, field, format!("{message} (fix: {fix})"))
}

/// A positive number inside [`crate::ocp::problem::SCALE_RANGE`], where the scaled NLP
/// is representable (forces, lengths and their products stay finite).
fn positive(file: &str, field: String, v: f64) -> Result<f64, ScenarioError> {
    let (lo, hi) = crate::ocp::problem::SCALE_RANGE;
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(err(
            file,
            field,
            format!("must be a positive number in [{lo:e}, {hi:e}], got {v}"),
            "give a number > 0 of a size the NLP can represent",
        ))
    }
}

fn coordinate(
    file: &str,
    field: String,
    name: &str,
    dof_names: &[String],
) -> Result<usize, ScenarioError> {
    dof_names.iter().position(|d| d == name).ok_or_else(|| {
        err(
            file,
            field,
            format!("`{name}` is not a coordinate of the model"),
            format!("use one of {dof_names:?}"),
        )
    })
}

fn muscle(
    file: &str,
    i: usize,
    m: &MuscleSpec,
    dof_names: &[String],
) -> Result<MuscleTendonUnit, ScenarioError> {
    let f = |name: &str| format!("muscles[{i}].{name}");
    let d = dof_names.len();
    let f_max = positive(file, f("max_isometric_force"), m.max_isometric_force)?;
    let l_opt = positive(file, f("optimal_fibre_length"), m.optimal_fibre_length)?;
    let alpha = m.pennation_angle.unwrap_or(0.0);
    if !(alpha.is_finite() && (0.0..std::f64::consts::FRAC_PI_2).contains(&alpha)) {
        return Err(err(
            file,
            f("pennation_angle"),
            format!("must lie in [0, pi/2) rad, got {alpha}"),
            "give the pennation angle at the optimal fibre length in radians",
        ));
    }
    let crosses: Option<Vec<usize>> = match &m.crosses {
        Some(list) => Some(
            list.iter()
                .enumerate()
                .map(|(k, n)| coordinate(file, format!("muscles[{i}].crosses[{k}]"), n, dof_names))
                .collect::<Result<_, _>>()?,
        ),
        None => None,
    };
    let check_crossed = |field: String, j: usize| -> Result<(), ScenarioError> {
        match &crosses {
            Some(c) if !c.contains(&j) => Err(err(
                file,
                field,
                format!(
                    "muscle `{}` does not cross `{}` (its `crosses` list)",
                    m.name, dof_names[j]
                ),
                "remove this entry, or add the coordinate to `crosses`",
            )),
            _ => Ok(()),
        }
    };
    let path = match (&m.moment_arms, &m.length_polynomial) {
        (Some(arms), None) => {
            let mut r = vec![0.0; d];
            for (name, &v) in arms {
                let field = format!("muscles[{i}].moment_arms.{name}");
                let j = coordinate(file, field.clone(), name, dof_names)?;
                if !v.is_finite() {
                    return Err(err(
                        file,
                        field,
                        "must be finite",
                        "give the moment arm in metres",
                    ));
                }
                check_crossed(field, j)?;
                r[j] = v;
            }
            MusclePath::ConstantMomentArms {
                length_at_zero: l_opt * alpha.cos(),
                moment_arms: r,
            }
        }
        (None, Some(poly)) if !poly.is_empty() => {
            let mut terms = Vec::new();
            for (k, t) in poly.iter().enumerate() {
                let mut exponents = vec![0; d];
                for (name, &e) in &t.exponents {
                    let field = format!("muscles[{i}].length_polynomial[{k}].exponents.{name}");
                    let j = coordinate(file, field.clone(), name, dof_names)?;
                    if e > 0 {
                        check_crossed(field, j)?;
                    }
                    exponents[j] = e;
                }
                if !t.coefficient.is_finite() {
                    return Err(err(
                        file,
                        format!("muscles[{i}].length_polynomial[{k}].coefficient"),
                        "must be finite",
                        "give the coefficient in m/rad^k",
                    ));
                }
                terms.push(Monomial {
                    coefficient: t.coefficient,
                    exponents,
                });
            }
            let path = MusclePath::Polynomial { terms };
            let x0 = path.length::<f64>(&vec![0.0; d]);
            if x0 <= 0.0 {
                return Err(err(
                    file,
                    f("length_polynomial"),
                    format!("l_MT(0) - l_ts = {x0} m must be positive"),
                    "give a positive constant term",
                ));
            }
            path
        }
        (Some(_), Some(_)) => {
            return Err(err(
                file,
                f("moment_arms"),
                "both `moment_arms` and `length_polynomial`",
                "give one of them",
            ))
        }
        _ => {
            return Err(err(
                file,
                f("moment_arms"),
                "neither `moment_arms` nor a nonempty `length_polynomial`",
                "give `moment_arms = { joint = r, ... }` [m]",
            ))
        }
    };
    if (0..d).all(|j| !path.crosses(j)) {
        return Err(err(
            file,
            f("moment_arms"),
            format!("muscle `{}` crosses no coordinate", m.name),
            "give a nonzero moment arm",
        ));
    }
    let mut unit = MuscleTendonUnit::new(&m.name, f_max, l_opt, alpha, path);
    if let Some(v) = m.max_contraction_velocity {
        unit.max_contraction_velocity = positive(file, f("max_contraction_velocity"), v)?;
    }
    if let Some(b) = m.fibre_damping {
        if !(b.is_finite() && b >= 0.0) {
            return Err(err(
                file,
                f("fibre_damping"),
                format!("must be finite and >= 0, got {b}"),
                "give a damping >= 0 (default 0.01)",
            ));
        }
        unit.fibre_damping = b;
    }
    Ok(unit)
}

fn bounds(file: &str, field: &str, b: Option<[f64; 2]>) -> Result<(f64, f64), ScenarioError> {
    let [lo, hi] = b.unwrap_or([0.01, 1.0]);
    if !(0.0..=1.0).contains(&lo) || !(0.0..=1.0).contains(&hi) || lo > hi {
        return Err(err(
            file,
            field,
            format!("[{lo}, {hi}] lies outside [0, 1] or is reversed"),
            "give [lower, upper] with 0 <= lower <= upper <= 1 (default [0.01, 1])",
        ));
    }
    Ok((lo, hi))
}

fn muscle_terms(
    file: &str,
    spec: &ScenarioFile,
    muscles: usize,
) -> Result<Vec<MuscleTerm>, ScenarioError> {
    let quantity = |n: &str| {
        if n == "min_excitation" {
            MuscleQuantity::Excitation
        } else {
            MuscleQuantity::Activation
        }
    };
    let c = &spec.criterion;
    let mut out = Vec::new();
    if let Some(n) = &c.name {
        if is_muscle_criterion(n) {
            out.push(MuscleTerm::new(quantity(n)));
        }
    }
    for (i, t) in c.terms.iter().flatten().enumerate() {
        if !is_muscle_criterion(&t.name) {
            if t.exponent.is_some() || t.muscle_weights.is_some() {
                return Err(err(
                    file,
                    format!("criterion.terms[{i}].exponent"),
                    format!("`{}` takes no exponent or muscle weights", t.name),
                    "remove them; they belong to min_excitation and min_activation",
                ));
            }
            continue;
        }
        let mut term = MuscleTerm::new(quantity(&t.name));
        term.weight = t.weight.unwrap_or(1.0);
        if !(term.weight.is_finite() && term.weight >= 0.0) {
            return Err(err(
                file,
                format!("criterion.terms[{i}].weight"),
                format!("must be finite and >= 0, got {}", term.weight),
                "give a finite weight >= 0",
            ));
        }
        if let Some(p) = t.exponent {
            if !(p.is_finite() && p >= 1.0) {
                return Err(err(
                    file,
                    format!("criterion.terms[{i}].exponent"),
                    format!("must be at least 1, got {p}"),
                    "give p >= 1 (2 by default; Crowninshield and Brand use 3)",
                ));
            }
            term.exponent = p;
        }
        if let Some(w) = &t.muscle_weights {
            if w.len() != muscles || w.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(err(
                    file,
                    format!("criterion.terms[{i}].muscle_weights"),
                    format!(
                        "needs {muscles} finite weights >= 0, one per muscle, got {}",
                        w.len()
                    ),
                    "give one weight per [[muscles]] entry, in their order",
                ));
            }
            term.muscle_weights = w.clone();
        }
        out.push(term);
    }
    Ok(out)
}

/// The muscle-driven problem of a scenario with `[[muscles]]` (None without), built on
/// the converted torque problem `base`.
pub fn convert_muscles(
    file: &str,
    spec: &ScenarioFile,
    base: &OptimalControlProblem,
    dof_names: &[String],
) -> Result<Option<MuscleDrivenProblem>, ScenarioError> {
    let Some(list) = &spec.muscles else {
        let muscle_named = spec
            .criterion
            .name
            .iter()
            .chain(spec.criterion.terms.iter().flatten().map(|t| &t.name))
            .any(|n| is_muscle_criterion(n));
        if muscle_named {
            return Err(err(
                file,
                "criterion",
                "a muscle criterion needs muscles",
                "add [[muscles]] entries, or use a torque criterion",
            ));
        }
        for (field, given) in [
            ("activation", spec.activation.is_some()),
            ("reserves", spec.reserves.is_some()),
        ] {
            if given {
                return Err(err(
                    file,
                    field,
                    format!("[{field}] without [[muscles]]"),
                    "add [[muscles]] entries or remove it",
                ));
            }
        }
        return Ok(None);
    };
    if list.is_empty() {
        return Err(err(
            file,
            "muscles",
            "the muscle list is empty",
            "give at least one [[muscles]] entry",
        ));
    }
    let mut units = Vec::new();
    for (i, m) in list.iter().enumerate() {
        if list[..i].iter().any(|o| o.name == m.name) {
            return Err(err(
                file,
                format!("muscles[{i}].name"),
                format!("`{}` is given twice", m.name),
                "give every muscle a unique name",
            ));
        }
        units.push(muscle(file, i, m, dof_names)?);
    }
    let a = spec.activation.clone().unwrap_or_default();
    let mut dynamics = ActivationDynamics::default();
    for (field, value, target) in [
        (
            "activation.activation_time",
            a.activation_time,
            &mut dynamics.activation_time,
        ),
        (
            "activation.deactivation_time",
            a.deactivation_time,
            &mut dynamics.deactivation_time,
        ),
        (
            "activation.smoothness",
            a.smoothness,
            &mut dynamics.smoothness,
        ),
    ] {
        if let Some(v) = value {
            *target = positive(file, field.into(), v)?;
        }
    }
    let reserves = match &spec.reserves {
        Some(r) => Some(Reserves {
            bound: positive(file, "reserves.bound".into(), r.bound)?,
            weight: positive(file, "reserves.weight".into(), r.weight)?,
        }),
        None => None,
    };
    let mut set = MuscleSet::new(units, dof_names.len());
    set.activation = dynamics;
    let problem = MuscleDrivenProblem {
        base: base.clone(),
        muscle_terms: muscle_terms(file, spec, set.len())?,
        muscles: set,
        excitation_bounds: bounds(file, "activation.excitation_bounds", a.excitation_bounds)?,
        activation_bounds: bounds(file, "activation.activation_bounds", a.activation_bounds)?,
        reserves,
    };
    problem
        .validate()
        .map_err(|e| err(file, "muscles", e, "correct the muscles or the criterion"))?;
    Ok(Some(problem))
}
