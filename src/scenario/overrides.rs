//! Overrides of scenario values by path, e.g. `target.position\[2\] = 0.05` or
//! `joints\[1\].bounds_deg\[1\] = 90`: the TOML text is parsed into a [`toml::Value`] tree, the
//! values are set, and the tree is written back as TOML and converted as usual.
//!
//! A path is a dotted list of keys, each optionally followed by array indices
//! (`bodies\[0\].shape.radius`). Aliases: `T` = `time.duration`, `N` = `time.intervals`,
//! `target.x` / `target.y` / `target.z` = `target.position\[0/1/2\]`.
//!
//! Numbers keep the TOML type of the value they replace: an integer field gets an integer
//! (`time.intervals = 20.0` becomes `20`), a float field a float. A missing key of an
//! existing table is created (it must then be a field of the schema); a missing array
//! element, or a value of another type than the one it replaces, is an error naming the path.
use super::{ScenarioError, ScenarioFile};
use std::fmt;
use toml::{Table, Value};

/// One override: a path and the value to put there.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The path as given (aliases allowed).
    pub path: String,
    /// The value.
    pub value: Value,
}

impl Override {
    /// An override of `path` by `value`.
    pub fn new(path: &str, value: Value) -> Self {
        Override {
            path: path.to_string(),
            value,
        }
    }

    /// Parses `path=value` (the value as in [`parse_value`]).
    pub fn parse(arg: &str) -> Result<Self, String> {
        let (path, value) = arg
            .split_once('=')
            .ok_or_else(|| format!("`{arg}`: expected PATH=VALUE, e.g. time.duration=0.8"))?;
        let path = path.trim();
        parse_path(path)?;
        Ok(Override::new(path, parse_value(value)))
    }
}

/// Why an override could not be applied.
#[derive(Debug)]
pub enum OverrideError {
    /// The scenario text itself is not TOML.
    Syntax {
        /// The scenario file.
        file: String,
        /// The TOML parser's message.
        message: String,
    },
    /// A path that does not exist or a value of the wrong type.
    Path {
        /// The scenario file.
        file: String,
        /// The path as given.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// The overridden scenario does not convert (e.g. a value out of its range).
    Scenario(ScenarioError),
}

impl fmt::Display for OverrideError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OverrideError::Syntax { file, message } => write!(f, "{file}: {message}"),
            OverrideError::Path {
                file,
                path,
                message,
            } => write!(f, "{file}: override `{path}`: {message}"),
            OverrideError::Scenario(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for OverrideError {}

/// One step of a path: a table key or an array index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Step {
    /// A key of a table.
    Key(String),
    /// An index into an array.
    Index(usize),
}

/// The canonical path of an alias (`T`, `N`, `target.x`, `target.y`, `target.z`), or the
/// path itself.
pub fn resolve_alias(path: &str) -> &str {
    match path.trim() {
        "T" => "time.duration",
        "N" => "time.intervals",
        "target.x" => "target.position[0]",
        "target.y" => "target.position[1]",
        "target.z" => "target.position[2]",
        p => p,
    }
}

/// Splits a path (aliases resolved) into its steps.
pub fn parse_path(path: &str) -> Result<Vec<Step>, String> {
    let canonical = resolve_alias(path);
    let bad = |why: &str| format!("`{path}`: {why} (a path looks like joints[1].bounds_deg[0])");
    if canonical.is_empty() {
        return Err(bad("empty path"));
    }
    let mut steps = Vec::new();
    for part in canonical.split('.') {
        let (key, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if key.is_empty()
            || !key
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return Err(bad(&format!("`{part}` is not a key")));
        }
        steps.push(Step::Key(key.to_string()));
        while !rest.is_empty() {
            let close = rest
                .find(']')
                .filter(|_| rest.starts_with('['))
                .ok_or_else(|| bad(&format!("malformed index in `{part}`")))?;
            let index: usize = rest[1..close]
                .trim()
                .parse()
                .map_err(|_| bad(&format!("`{}` is not an index", &rest[1..close])))?;
            steps.push(Step::Index(index));
            rest = &rest[close + 1..];
        }
    }
    Ok(steps)
}

/// A command-line value as TOML: an integer, a float, `true`/`false`, or else a string
/// (quotes around it are removed).
pub fn parse_value(text: &str) -> Value {
    let t = text.trim();
    if let Ok(i) = t.parse::<i64>() {
        return Value::Integer(i);
    }
    if let Ok(x) = t.parse::<f64>() {
        return Value::Float(x);
    }
    match t {
        "true" => return Value::Boolean(true),
        "false" => return Value::Boolean(false),
        _ => {}
    }
    let unquoted = t
        .strip_prefix('"')
        .and_then(|s| s.strip_suffix('"'))
        .or_else(|| t.strip_prefix('\'').and_then(|s| s.strip_suffix('\'')))
        .unwrap_or(t);
    Value::String(unquoted.to_string())
}

fn type_name(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a float",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a date",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

/// `value` converted to the TOML type of `old` (integer <-> float for numbers).
fn coerce(old: &Value, value: Value) -> Result<Value, String> {
    match (old, value) {
        (Value::Integer(_), Value::Integer(i)) => Ok(Value::Integer(i)),
        (Value::Integer(_), Value::Float(x)) => {
            if x.fract() == 0.0 && x.abs() < 9.0e15 {
                Ok(Value::Integer(x as i64))
            } else {
                Err(format!("expects an integer, got {x}"))
            }
        }
        (Value::Float(_), Value::Float(x)) => Ok(Value::Float(x)),
        (Value::Float(_), Value::Integer(i)) => Ok(Value::Float(i as f64)),
        (Value::String(_), Value::String(s)) => Ok(Value::String(s)),
        (Value::Boolean(_), Value::Boolean(b)) => Ok(Value::Boolean(b)),
        (Value::Array(_), _) | (Value::Table(_), _) => Err(format!(
            "is {}; give the path of one of its values (e.g. `...[0]` or `....key`)",
            type_name(old)
        )),
        (old, v) => Err(format!(
            "expects {} (like {old}), got {} `{v}`",
            type_name(old),
            type_name(&v)
        )),
    }
}

/// Sets the value at `path` in the tree `root`; returns true when the last key was
/// created (it did not exist). Errors are the message only (without file and path).
pub fn set(root: &mut Table, path: &str, value: Value) -> Result<bool, String> {
    let steps = parse_path(path)?;
    let mut created = false;
    let mut node: &mut Value = {
        let Step::Key(first) = &steps[0] else {
            unreachable!("a path starts with a key")
        };
        if !root.contains_key(first) {
            if steps.len() == 1 {
                root.insert(first.clone(), value);
                return Ok(true);
            }
            if matches!(steps[1], Step::Index(_)) {
                return Err(format!("the scenario has no `{first}`"));
            }
            root.insert(first.clone(), Value::Table(Table::new()));
            created = true;
        }
        root.get_mut(first).expect("present")
    };
    let mut walked = match &steps[0] {
        Step::Key(k) => k.clone(),
        Step::Index(_) => unreachable!(),
    };
    for (i, step) in steps.iter().enumerate().skip(1) {
        let last = i + 1 == steps.len();
        match step {
            Step::Key(k) => {
                let Value::Table(t) = node else {
                    return Err(format!(
                        "`{walked}` is {}, not a table with `{k}`",
                        type_name(node)
                    ));
                };
                if !t.contains_key(k) {
                    if last {
                        t.insert(k.clone(), value);
                        return Ok(true);
                    }
                    if matches!(steps[i + 1], Step::Index(_)) {
                        return Err(format!("`{walked}` has no `{k}`"));
                    }
                    t.insert(k.clone(), Value::Table(Table::new()));
                    created = true;
                }
                node = t.get_mut(k).expect("present");
                walked = format!("{walked}.{k}");
            }
            Step::Index(j) => {
                let Value::Array(a) = node else {
                    return Err(format!("`{walked}` is {}, not an array", type_name(node)));
                };
                let len = a.len();
                node = a.get_mut(*j).ok_or_else(|| {
                    format!("`{walked}` has {len} elements, index {j} is out of range")
                })?;
                walked = format!("{walked}[{j}]");
            }
        }
    }
    let new = if created { value } else { coerce(node, value)? };
    *node = new;
    Ok(created)
}

/// The scenario text with the overrides applied (as TOML text), and the paths whose keys
/// were created.
pub fn apply(
    text: &str,
    file: &str,
    overrides: &[Override],
) -> Result<(String, Vec<String>), OverrideError> {
    let mut root: Table = toml::from_str(text).map_err(|e| OverrideError::Syntax {
        file: file.to_string(),
        message: e.to_string().trim_end().to_string(),
    })?;
    let mut created = Vec::new();
    for o in overrides {
        let new =
            set(&mut root, &o.path, o.value.clone()).map_err(|message| OverrideError::Path {
                file: file.to_string(),
                path: o.path.clone(),
                message,
            })?;
        if new {
            created.push(o.path.clone());
        }
    }
    let out = toml::to_string(&root).map_err(|e| OverrideError::Syntax {
        file: file.to_string(),
        message: e.to_string(),
    })?;
    // A created key must be a field of the schema.
    if !created.is_empty() {
        if let Err(e) = toml::from_str::<ScenarioFile>(&out) {
            return Err(OverrideError::Path {
                file: file.to_string(),
                path: created.join(", "),
                message: format!(
                    "not a field of the scenario format: {}",
                    e.message().trim_end()
                ),
            });
        }
    }
    Ok((out, created))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = r#"
name = "x"
[[bodies]]
name = "a"
shape = { type = "cylinder", length = 0.05, radius = 0.01 }
density = 1100.0
[[joints]]
name = "j0"
type = "revolute"
parent = "base"
child = "a"
bounds_deg = [-45.0, 45.0]
[[joints]]
name = "j1"
type = "revolute"
parent = "a"
child = "b"
bounds_deg = [0.0, 100.0]
[time]
duration = 1.0
intervals = 50
[target]
position = [0.0, 0.049, 0.04]
[criterion]
name = "min_effort"
[solver]
starts = 8
"#;

    fn tree() -> Table {
        toml::from_str(TEXT).unwrap()
    }

    fn get<'a>(t: &'a Table, path: &str) -> &'a Value {
        let mut v: Option<&Value> = None;
        for step in parse_path(path).unwrap() {
            v = Some(match (v, step) {
                (None, Step::Key(k)) => &t[&k],
                (Some(Value::Table(t)), Step::Key(k)) => &t[&k],
                (Some(Value::Array(a)), Step::Index(i)) => &a[i],
                _ => panic!("bad path"),
            });
        }
        v.unwrap()
    }

    #[test]
    fn paths_and_aliases() {
        assert_eq!(
            parse_path("joints[1].bounds_deg[0]").unwrap(),
            vec![
                Step::Key("joints".into()),
                Step::Index(1),
                Step::Key("bounds_deg".into()),
                Step::Index(0)
            ]
        );
        assert_eq!(resolve_alias("T"), "time.duration");
        assert_eq!(resolve_alias("N"), "time.intervals");
        assert_eq!(resolve_alias("target.z"), "target.position[2]");
        assert_eq!(resolve_alias("target.x"), "target.position[0]");
        assert!(parse_path("a[x]").is_err());
        assert!(parse_path("a..b").is_err());
        assert!(parse_path("a[1").is_err());
        assert!(parse_path("").is_err());
    }

    #[test]
    fn values() {
        assert_eq!(parse_value("3"), Value::Integer(3));
        assert_eq!(parse_value("0.5"), Value::Float(0.5));
        assert_eq!(parse_value("1e-3"), Value::Float(1e-3));
        assert_eq!(parse_value("true"), Value::Boolean(true));
        assert_eq!(parse_value("min_jerk"), Value::String("min_jerk".into()));
        assert_eq!(parse_value("'min_jerk'"), Value::String("min_jerk".into()));
        let o = Override::parse("target.z=0.03").unwrap();
        assert_eq!(o.path, "target.z");
        assert_eq!(o.value, Value::Float(0.03));
        assert!(Override::parse("target.z").is_err());
    }

    #[test]
    fn nested_values_keep_their_type() {
        let mut t = tree();
        assert!(!set(&mut t, "time.duration", Value::Integer(2)).unwrap());
        assert_eq!(get(&t, "time.duration"), &Value::Float(2.0));
        set(&mut t, "N", Value::Float(20.0)).unwrap();
        assert_eq!(get(&t, "time.intervals"), &Value::Integer(20));
        set(&mut t, "solver.starts", Value::Integer(1)).unwrap();
        assert_eq!(get(&t, "solver.starts"), &Value::Integer(1));
        set(&mut t, "criterion.name", Value::String("min_jerk".into())).unwrap();
        assert_eq!(get(&t, "criterion.name").as_str(), Some("min_jerk"));
        set(&mut t, "bodies[0].shape.radius", Value::Float(0.02)).unwrap();
        assert_eq!(get(&t, "bodies[0].shape.radius"), &Value::Float(0.02));
    }

    #[test]
    fn arrays_and_aliases() {
        let mut t = tree();
        set(&mut t, "joints[1].bounds_deg[1]", Value::Integer(90)).unwrap();
        assert_eq!(get(&t, "joints[1].bounds_deg[1]"), &Value::Float(90.0));
        assert_eq!(get(&t, "joints[1].bounds_deg[0]"), &Value::Float(0.0));
        set(&mut t, "target.z", Value::Float(0.05)).unwrap();
        set(&mut t, "target.y", Value::Float(0.06)).unwrap();
        assert_eq!(get(&t, "target.position[2]"), &Value::Float(0.05));
        assert_eq!(get(&t, "target.position[1]"), &Value::Float(0.06));
        set(&mut t, "T", Value::Float(0.5)).unwrap();
        assert_eq!(get(&t, "time.duration"), &Value::Float(0.5));
    }

    #[test]
    fn errors_name_the_problem() {
        let mut t = tree();
        let e = set(&mut t, "joints[5].bounds_deg[1]", Value::Float(1.0)).unwrap_err();
        assert!(e.contains("out of range"), "{e}");
        let e = set(&mut t, "target.position[3]", Value::Float(1.0)).unwrap_err();
        assert!(e.contains("`target.position` has 3 elements"), "{e}");
        let e = set(&mut t, "N", Value::Float(20.5)).unwrap_err();
        assert!(e.contains("expects an integer"), "{e}");
        let e = set(&mut t, "T", Value::String("long".into())).unwrap_err();
        assert!(e.contains("expects a float"), "{e}");
        let e = set(&mut t, "target.position", Value::Float(1.0)).unwrap_err();
        assert!(e.contains("is an array"), "{e}");
        let e = set(&mut t, "time.duration.x", Value::Float(1.0)).unwrap_err();
        assert!(e.contains("not a table"), "{e}");
        let e = set(&mut t, "nothing[0]", Value::Float(1.0)).unwrap_err();
        assert!(e.contains("no `nothing`"), "{e}");
    }

    #[test]
    fn apply_names_file_and_path() {
        let (text, created) = apply(
            TEXT,
            "f.toml",
            &[
                Override::new("T", Value::Float(0.5)),
                Override::new("solver.max_iter", Value::Integer(2)),
            ],
        )
        .unwrap();
        assert_eq!(created, vec!["solver.max_iter".to_string()]);
        let t: Table = toml::from_str(&text).unwrap();
        assert_eq!(get(&t, "time.duration"), &Value::Float(0.5));
        assert_eq!(get(&t, "solver.max_iter"), &Value::Integer(2));
        let e = apply(
            TEXT,
            "f.toml",
            &[Override::new("time.duraton", Value::Float(0.5))],
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("f.toml") && e.contains("`time.duraton`"), "{e}");
        let e = apply(
            TEXT,
            "f.toml",
            &[Override::new("target.position[7]", Value::Float(0.5))],
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("f.toml") && e.contains("`target.position[7]`"),
            "{e}"
        );
    }

    #[test]
    fn parse_with_overrides_converts_the_overridden_scenario() {
        let text = include_str!("../../scenarios/index_finger.toml");
        let s = crate::scenario::parse_with_overrides(
            text,
            "index_finger.toml",
            &[
                Override::new("T", Value::Float(0.5)),
                Override::new("N", Value::Integer(20)),
                Override::new("target.z", Value::Float(0.05)),
                Override::new("solver.starts", Value::Integer(1)),
                Override::new("joints[1].bounds_deg[1]", Value::Integer(90)),
                Override::new("criterion.name", Value::String("min_jerk".into())),
            ],
        )
        .unwrap();
        assert_eq!(s.problem.duration, 0.5);
        assert_eq!(s.problem.intervals, 20);
        assert_eq!(s.options.starts, 1);
        assert!((s.problem.joint_bounds[1].1 - 90f64.to_radians()).abs() < 1e-15);
        assert_eq!(s.problem.criterion.name(), "min_jerk");
        match &s.problem.target {
            crate::ocp::Target::Point { position, .. } => {
                assert_eq!(position.as_slice(), [0.0, 0.049, 0.05])
            }
            _ => panic!("a point target"),
        }
        // Out of range after the override: the scenario's own check names the field.
        let e = crate::scenario::parse_with_overrides(
            text,
            "index_finger.toml",
            &[Override::new("N", Value::Integer(2))],
        )
        .unwrap_err();
        assert!(matches!(e, OverrideError::Scenario(_)), "{e}");
        assert!(e.to_string().contains("time.intervals"), "{e}");
    }
}
