//! Every kind of bad scenario file is rejected with a message that names the file, the
//! line and column, the field path, what is wrong and the fix. The fixtures are the index
//! finger scenario (`scenarios/index_finger.toml`, inline below) with one line replaced.
use dmocc::scenario::{self, ScenarioError};

/// `scenarios/index_finger.toml` without its comments.
const BASE: &str = r#"name = "index_finger"
description = "Index finger (3 phalanges, MCP/PIP/DIP revolute) moving from outstretched to a grasp posture, rest to rest."
gravity = [0.0, 0.0, -9.81]

[[bodies]]
name = "proximal"
shape = { type = "cylinder", length = 0.0466, radius = 0.0100 }
density = 1100.0

[[bodies]]
name = "medial"
shape = { type = "cylinder", length = 0.0272, radius = 0.0090 }
density = 1100.0

[[bodies]]
name = "distal"
shape = { type = "cone", length = 0.0184, radius = 0.0080 }
density = 1100.0

[[joints]]
name = "mcp"
type = "revolute"
parent = "base"
child = "proximal"
axis = [1.0, 0.0, 0.0]
bounds_deg = [-45.0, 45.0]

[[joints]]
name = "pip"
type = "revolute"
parent = "proximal"
child = "medial"
axis = [1.0, 0.0, 0.0]
bounds_deg = [0.0, 100.0]

[[joints]]
name = "dip"
type = "revolute"
parent = "medial"
child = "distal"
axis = [1.0, 0.0, 0.0]
bounds_deg = [0.0, 70.0]

[controls]
torque_bounds = [-1.0, 1.0]

[time]
duration = 1.0
intervals = 50

[boundary]
initial_momentum = "rest"
final_momentum = "rest"

[target]
body = "distal"
position = [0.0, 0.049, 0.04]

[criterion]
name = "min_effort"

[solver]
tol = 1e-8
max_iter = 3000
starts = 8
"#;

const FILE: &str = "scenarios/x.toml";

/// BASE with the `k`-th (0-based) occurrence of the line `old` replaced by `new`.
fn replace_nth(old: &str, new: &str, k: usize) -> String {
    let mut seen = 0;
    let mut found = false;
    let lines: Vec<String> = BASE
        .lines()
        .map(|l| {
            if l == old {
                seen += 1;
                if seen == k + 1 {
                    found = true;
                    return new.to_string();
                }
            }
            l.to_string()
        })
        .collect();
    assert!(found, "the fixture has no line {old:?} (occurrence {k})");
    lines.join("\n") + "\n"
}

/// BASE with the line `old` (its first occurrence) replaced by `new`.
fn with(old: &str, new: &str) -> String {
    replace_nth(old, new, 0)
}

/// 1-based (line, column) of `needle` inside the first line of `text` containing `line`.
fn at(text: &str, line: &str, needle: &str) -> (usize, usize) {
    let (k, l) = text
        .lines()
        .enumerate()
        .find(|(_, l)| l.contains(line))
        .unwrap_or_else(|| panic!("no line contains {line:?}"));
    let col = l
        .find(needle)
        .unwrap_or_else(|| panic!("{needle:?} not in {l:?}"));
    (k + 1, l[..col].chars().count() + 1)
}

/// Parses `text`, expects an error at `pos` about `field` whose message contains `words`
/// and a fix; returns the message.
fn fails(text: &str, field: &str, pos: (usize, usize), words: &[&str]) -> String {
    let e = scenario::parse(text, FILE).expect_err("the scenario must be rejected");
    let msg = e.to_string();
    let head = format!("{FILE}:{}:{}: field `{field}`: ", pos.0, pos.1);
    assert!(msg.starts_with(&head), "expected {head:?}..., got:\n{msg}");
    for w in words {
        assert!(msg.contains(w), "{w:?} missing from:\n{msg}");
    }
    assert!(msg.contains("(fix: "), "no fix in:\n{msg}");
    assert!(!msg.contains('\n'), "not one line:\n{msg}");
    assert_eq!(e.field(), field);
    assert_eq!(e.position(), Some(pos));
    msg
}

/// Like [`fails`], for an error in convert.rs (physical sense).
fn invalid(text: &str, field: &str, pos: (usize, usize), words: &[&str]) -> String {
    let msg = fails(text, field, pos, words);
    let e = scenario::parse(text, FILE).unwrap_err();
    assert!(matches!(e, ScenarioError::Invalid { .. }), "{e:?}");
    msg
}

/// Like [`fails`], for an error of the TOML parser or the schema.
fn syntax(text: &str, field: &str, pos: (usize, usize), words: &[&str]) -> String {
    let msg = fails(text, field, pos, words);
    let e = scenario::parse(text, FILE).unwrap_err();
    assert!(matches!(e, ScenarioError::Syntax { .. }), "{e:?}");
    msg
}

const RADIUS_1: &str = r#"shape = { type = "cylinder", length = 0.0272, radius = 0.0090 }"#;

#[test]
fn the_fixture_is_valid() {
    let s = scenario::parse(BASE, FILE).unwrap();
    assert_eq!(s.problem.intervals, 50);
    assert_eq!(s.dof_names, ["mcp", "pip", "dip"]);
}

// ---- schema: unknown, misspelled, missing fields, wrong types, malformed TOML ----

#[test]
fn misspelled_field_lists_the_expected_names() {
    let t = with(
        RADIUS_1,
        r#"shape = { type = "cylinder", length = 0.0272, radiu = 0.0090 }"#,
    );
    let msg = syntax(
        &t,
        "bodies[1].shape.radiu",
        at(&t, "radiu =", "{"),
        &[
            "unknown field `radiu`",
            "expected `length` or `radius`",
            "spelling",
        ],
    );
    println!("{msg}");
}

#[test]
fn unknown_top_level_table_lists_the_expected_names() {
    let t = with("[time]", "[tme]");
    syntax(
        &t,
        "tme",
        at(&t, "[tme]", "tme"),
        &["unknown field `tme`", "`time`", "`criterion`"],
    );
}

#[test]
fn unknown_field_in_a_joint() {
    let t = replace_nth("axis = [1.0, 0.0, 0.0]", "axes = [1.0, 0.0, 0.0]", 1);
    syntax(
        &t,
        "joints[1].axes",
        at(&t, "axes", "axes"),
        &["unknown field `axes`", "`axis`"],
    );
}

#[test]
fn wrong_type_names_the_expected_type() {
    let t = with("intervals = 50", r#"intervals = "50""#);
    let msg = syntax(
        &t,
        "time.intervals",
        at(&t, "intervals", "\"50\""),
        &[
            "invalid type: string \"50\"",
            "expected usize",
            "expected type",
        ],
    );
    println!("{msg}");
}

#[test]
fn negative_integer_where_a_count_is_expected() {
    let t = with("starts = 8", "starts = -8");
    syntax(
        &t,
        "solver.starts",
        at(&t, "starts", "-8"),
        &["-8", "usize"],
    );
}

#[test]
fn missing_required_field_names_it() {
    let t = with(
        RADIUS_1,
        r#"shape = { type = "cylinder", length = 0.0272 }"#,
    );
    let msg = syntax(
        &t,
        "bodies[1].shape.radius",
        at(&t, "length = 0.0272", "{"),
        &["missing field `radius`", "add `radius = ...`"],
    );
    println!("{msg}");
}

#[test]
fn missing_required_table_names_it() {
    let t = with("[time]", "").replace("duration = 1.0\nintervals = 50\n", "");
    syntax(&t, "time", (1, 1), &["missing field `time`", "add `time"]);
}

#[test]
fn wrong_array_length() {
    let t = with("axis = [1.0, 0.0, 0.0]", "axis = [1.0, 0.0]");
    syntax(
        &t,
        "joints[0].axis",
        at(&t, "axis = [1.0, 0.0]", "["),
        &["invalid length 2", "array of length 3"],
    );
}

#[test]
fn unknown_shape_type() {
    let t = with(
        RADIUS_1,
        r#"shape = { type = "tube", length = 0.0272, radius = 0.0090 }"#,
    );
    syntax(
        &t,
        "bodies[1].shape.type",
        at(&t, "tube", "\"tube\""),
        &["unknown variant `tube`", "`cylinder`", "`cone`"],
    );
}

#[test]
fn bounds_of_the_wrong_form() {
    let t = with("bounds_deg = [0.0, 100.0]", r#"bounds_deg = "wide""#);
    syntax(
        &t,
        "joints[1].bounds_deg",
        at(&t, "wide", "\"wide\""),
        &["expected one value", "[lower, upper] pair"],
    );
}

#[test]
fn malformed_toml_names_line_and_column() {
    let t = with(
        "position = [0.0, 0.049, 0.04]",
        "position = [0.0, 0.049 0.04]",
    );
    let e = scenario::parse(&t, FILE).unwrap_err();
    let msg = e.to_string();
    let (line, col) = at(&t, "position", "0.049");
    assert!(msg.starts_with(&format!("{FILE}:{line}:{col}: ")), "{msg}");
    assert!(msg.contains("field `target.position"), "{msg}");
    assert!(
        msg.contains("expected") && msg.contains("TOML syntax"),
        "{msg}"
    );
    println!("{msg}");
}

#[test]
fn duplicate_key_names_it() {
    let t = with("tol = 1e-8", "tol = 1e-8\ntol = 1e-6");
    syntax(
        &t,
        "solver.tol",
        at(&t, "tol = 1e-6", "tol"),
        &["duplicate key", "once"],
    );
}

#[test]
fn file_that_is_not_there() {
    let e = scenario::load(std::path::Path::new("scenarios/no_such_file.toml")).unwrap_err();
    assert!(matches!(e, ScenarioError::Io { .. }));
    assert!(e
        .to_string()
        .starts_with("scenarios/no_such_file.toml: cannot read"));
}

// ---- physical sense: lengths, radii, masses, densities ----

#[test]
fn negative_radius() {
    let t = with(
        RADIUS_1,
        r#"shape = { type = "cylinder", length = 0.0272, radius = -1 }"#,
    );
    let msg = invalid(
        &t,
        "bodies[1].shape.radius",
        at(&t, "radius = -1", "-1"),
        &[
            "must be a positive finite number, got -1",
            "give a number > 0",
        ],
    );
    println!("{msg}");
}

#[test]
fn zero_length() {
    let t = with(
        RADIUS_1,
        r#"shape = { type = "cylinder", length = 0, radius = 0.009 }"#,
    );
    invalid(
        &t,
        "bodies[1].shape.length",
        at(&t, "length = 0,", "0,"),
        &["got 0"],
    );
}

#[test]
fn infinite_length() {
    let t = with(
        RADIUS_1,
        r#"shape = { type = "cylinder", length = inf, radius = 0.009 }"#,
    );
    invalid(
        &t,
        "bodies[1].shape.length",
        at(&t, "length = inf", "inf"),
        &["got inf"],
    );
}

#[test]
fn nan_density() {
    let t = replace_nth("density = 1100.0", "density = nan", 2);
    invalid(&t, "bodies[2].density", at(&t, "nan", "nan"), &["got NaN"]);
}

#[test]
fn negative_density_and_zero_mass() {
    let t = with("density = 1100.0", "density = -1100.0");
    invalid(
        &t,
        "bodies[0].density",
        at(&t, "-1100", "-1100"),
        &["got -1100"],
    );
    let t = with("density = 1100.0", "mass = 0.0");
    invalid(
        &t,
        "bodies[0].mass",
        at(&t, "mass = 0.0", "0.0"),
        &["got 0"],
    );
}

#[test]
fn density_and_mass_both_or_neither() {
    let t = with("density = 1100.0", "density = 1100.0\nmass = 0.01");
    invalid(
        &t,
        "bodies[0].mass",
        at(&t, "mass = 0.01", "0.01"),
        &["not both"],
    );
    let t = replace_nth("density = 1100.0", "", 1);
    // The position of the table that lacks the field: its header.
    invalid(
        &t,
        "bodies[1].density",
        (base_line(r#"name = "medial""#) - 1, 1),
        &["neither `density` nor `mass`"],
    );
}

#[test]
fn dimensions_that_overflow_the_mass() {
    let t = with(
        RADIUS_1,
        r#"shape = { type = "cylinder", length = 1e200, radius = 1e200 }"#,
    );
    invalid(&t, "bodies[1].shape", at(&t, "1e200", "{"), &["not"]);
}

#[test]
fn box_with_a_negative_edge() {
    let t = with(
        RADIUS_1,
        r#"shape = { type = "box", size = [0.01, -0.02, 0.01] }"#,
    );
    invalid(
        &t,
        "bodies[1].shape.size[1]",
        at(&t, "box", "-0.02"),
        &["got -0.02"],
    );
}

#[test]
fn given_inertia_not_finite() {
    let t = with(
        RADIUS_1,
        r#"shape = { type = "given", centre_of_mass = [0.0, 0.01, 0.0], inertia = [[1e-7, 0.0, 0.0], [0.0, inf, 0.0], [0.0, 0.0, 1e-7]] }"#,
    )
    .replace("density = 1100.0\n\n[[bodies]]\nname = \"distal\"", "mass = 0.01\n\n[[bodies]]\nname = \"distal\"");
    invalid(
        &t,
        "bodies[1].shape.inertia[1]",
        at(&t, "given", "[0.0, inf"),
        &["finite"],
    );
}

/// 1-based line of the first line of BASE equal to `line`.
fn base_line(line: &str) -> usize {
    BASE.lines().position(|l| l == line).expect("line in BASE") + 1
}

#[test]
fn duplicate_and_reserved_body_names() {
    let line = base_line(r#"name = "medial""#);
    let t = with(r#"name = "medial""#, r#"name = "proximal""#);
    invalid(
        &t,
        "bodies[1].name",
        (line, 8),
        &["`proximal` is used twice", "own name"],
    );
    let t = with(r#"name = "medial""#, r#"name = "base""#);
    invalid(&t, "bodies[1].name", (line, 8), &["reserved name `base`"]);
}

// ---- the time grid ----

#[test]
fn too_few_intervals() {
    for n in ["3", "0"] {
        let t = with("intervals = 50", &format!("intervals = {n}"));
        invalid(
            &t,
            "time.intervals",
            at(&t, "intervals", n),
            &[&format!("N = {n} is too small"), "at least 4"],
        );
    }
}

#[test]
fn too_many_intervals() {
    let t = with("intervals = 50", "intervals = 1000000000");
    invalid(
        &t,
        "time.intervals",
        at(&t, "intervals", "1"),
        &["too large"],
    );
}

#[test]
fn non_positive_or_non_finite_duration() {
    for v in ["0.0", "-1.0", "inf", "nan"] {
        let t = with("duration = 1.0", &format!("duration = {v}"));
        invalid(
            &t,
            "time.duration",
            at(&t, "duration", v),
            &["positive finite"],
        );
    }
}

// ---- bounds and the initial configuration ----

#[test]
fn bounds_with_lower_above_upper() {
    let t = with("bounds_deg = [0.0, 100.0]", "bounds_deg = [100.0, 0.0]");
    let msg = invalid(
        &t,
        "joints[1].bounds_deg",
        at(&t, "bounds_deg = [100.0", "["),
        &["lower 100 > upper 0", "[lower, upper]"],
    );
    println!("{msg}");
}

#[test]
fn nan_bound() {
    let t = with("bounds_deg = [0.0, 100.0]", "bounds_deg = [0.0, nan]");
    invalid(
        &t,
        "joints[1].bounds_deg",
        at(&t, "nan", "["),
        &["hold nan"],
    );
}

#[test]
fn infinite_bounds_are_fine_but_must_admit_a_value() {
    let t = with("bounds_deg = [0.0, 100.0]", "bounds_deg = [-inf, inf]");
    let s = scenario::parse(&t, FILE).expect("an unbounded joint is fine");
    assert_eq!(
        s.problem.joint_bounds[1],
        (f64::NEG_INFINITY, f64::INFINITY)
    );
    let t = with("bounds_deg = [0.0, 100.0]", "bounds_deg = [inf, inf]");
    invalid(
        &t,
        "joints[1].bounds_deg",
        at(&t, "[inf", "["),
        &["admit no value"],
    );
}

#[test]
fn per_dof_bounds_of_the_wrong_count() {
    let t = with(
        "bounds_deg = [0.0, 100.0]",
        "bounds_deg = [[0.0, 100.0], [0.0, 1.0]]",
    );
    invalid(
        &t,
        "joints[1].bounds_deg",
        at(&t, "[[0.0", "["),
        &["has 2 entries", "1 degree(s) of freedom"],
    );
}

#[test]
fn torque_bounds_with_lower_above_upper() {
    let t = with("torque_bounds = [-1.0, 1.0]", "torque_bounds = [1.0, -1.0]");
    invalid(
        &t,
        "controls.torque_bounds",
        at(&t, "torque_bounds", "["),
        &["lower 1 > upper -1"],
    );
    let t = with(
        "bounds_deg = [0.0, 70.0]",
        "bounds_deg = [0.0, 70.0]\ntorque_bounds = [2.0, -inf]",
    );
    invalid(
        &t,
        "joints[2].torque_bounds",
        at(&t, "torque_bounds = [2.0", "["),
        &["lower 2 > upper -inf"],
    );
}

#[test]
fn initial_configuration_outside_its_bounds() {
    let t = with(
        "bounds_deg = [-45.0, 45.0]",
        "bounds_deg = [-45.0, 45.0]\ninitial_deg = 50.0",
    );
    let msg = invalid(
        &t,
        "joints[0].initial_deg",
        at(&t, "initial_deg", "50.0"),
        &[
            "initial angle 50 deg lies outside the bounds [-45, 45] deg",
            "within `bounds_deg`",
        ],
    );
    println!("{msg}");
    let t = with(
        "bounds_deg = [-45.0, 45.0]",
        "bounds_deg = [-45.0, 45.0]\ninitial_deg = nan",
    );
    invalid(
        &t,
        "joints[0].initial_deg",
        at(&t, "initial_deg", "nan"),
        &["NaN"],
    );
}

#[test]
fn negative_stiffness_and_nan_rest_angle() {
    let t = with(
        "bounds_deg = [0.0, 70.0]",
        "bounds_deg = [0.0, 70.0]\nstiffness = -0.1",
    );
    invalid(
        &t,
        "joints[2].stiffness",
        at(&t, "stiffness", "-0.1"),
        &[">= 0"],
    );
    let t = with(
        "bounds_deg = [0.0, 70.0]",
        "bounds_deg = [0.0, 70.0]\nrest_deg = inf",
    );
    invalid(
        &t,
        "joints[2].rest_deg",
        at(&t, "rest_deg", "inf"),
        &["finite"],
    );
}

// ---- the tree of joints ----

#[test]
fn joint_naming_a_missing_body() {
    let t = with(r#"child = "medial""#, r#"child = "middle""#);
    let msg = invalid(
        &t,
        "joints[1].child",
        at(&t, "middle", "\"middle\""),
        &[
            "names the body `middle`, which does not exist",
            "\"medial\"",
        ],
    );
    println!("{msg}");
    let t = with(r#"parent = "medial""#, r#"parent = "middle""#);
    invalid(
        &t,
        "joints[2].parent",
        at(&t, "middle", "\"middle\""),
        &["`middle`"],
    );
}

#[test]
fn cycle_in_the_tree() {
    let t = with(r#"parent = "base""#, r#"parent = "distal""#);
    let msg = invalid(
        &t,
        "joints[0].parent",
        at(&t, r#"parent = "distal""#, "\"distal\""),
        &["cycle", "end at `base`"],
    );
    println!("{msg}");
}

#[test]
fn body_that_is_its_own_parent() {
    let t = with(r#"parent = "medial""#, r#"parent = "distal""#);
    invalid(
        &t,
        "joints[2].parent",
        at(&t, r#"parent = "distal""#, "\"distal\""),
        &["cycle"],
    );
}

#[test]
fn body_with_two_joints_and_body_with_none() {
    let t = with(r#"child = "distal""#, r#"child = "medial""#);
    let line = base_line(r#"child = "distal""#);
    invalid(
        &t,
        "joints[2].child",
        (line, 9),
        &["body `medial` is already the child of joint `pip`"],
    );
    // Remove the last joint: the distal phalanx hangs from nothing.
    let t = BASE.replace(
        "[[joints]]\nname = \"dip\"\ntype = \"revolute\"\nparent = \"medial\"\nchild = \"distal\"\naxis = [1.0, 0.0, 0.0]\nbounds_deg = [0.0, 70.0]\n",
        "",
    );
    invalid(
        &t,
        "bodies[2].name",
        at(&t, r#"name = "distal""#, "\"distal\""),
        &["attached by no joint", "child = \"distal\""],
    );
}

#[test]
fn unknown_joint_type_and_duplicate_joint_name() {
    let t = replace_nth(r#"type = "revolute""#, r#"type = "hinge""#, 1);
    invalid(
        &t,
        "joints[1].type",
        at(&t, "hinge", "\"hinge\""),
        &["`hinge`", "revolute"],
    );
    let t = with(r#"name = "pip""#, r#"name = "mcp""#);
    let line = base_line(r#"name = "pip""#);
    invalid(&t, "joints[1].name", (line, 8), &["`mcp` is used twice"]);
}

#[test]
fn zero_and_infinite_axes() {
    let t = with("axis = [1.0, 0.0, 0.0]", "axis = [0.0, 0.0, 0.0]");
    invalid(&t, "joints[0].axis", at(&t, "axis", "["), &["nonzero"]);
    let t = with("axis = [1.0, 0.0, 0.0]", "axis = [inf, 0.0, 0.0]");
    invalid(&t, "joints[0].axis", at(&t, "axis", "["), &["finite"]);
}

#[test]
fn missing_axis_of_a_revolute_joint() {
    let t = with("axis = [1.0, 0.0, 0.0]", "");
    invalid(
        &t,
        "joints[0].axis",
        (base_line(r#"name = "mcp""#) - 1, 1),
        &["needs `axis`", "axis = [x, y, z]"],
    );
}

#[test]
fn non_finite_gravity_and_joint_point() {
    let t = with("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, 0.0, -inf]");
    invalid(&t, "gravity", at(&t, "gravity", "["), &["finite"]);
    let t = with(
        "bounds_deg = [0.0, 70.0]",
        "bounds_deg = [0.0, 70.0]\nparent_point = [0.0, nan, 0.0]",
    );
    invalid(
        &t,
        "joints[2].parent_point",
        at(&t, "parent_point", "["),
        &["finite"],
    );
}

// ---- the target ----

#[test]
fn target_farther_than_the_chain_reaches() {
    let t = with(
        "position = [0.0, 0.049, 0.04]",
        "position = [0.0, 0.2, 0.04]",
    );
    let msg = invalid(
        &t,
        "target.position",
        at(&t, "position", "["),
        &[
            "farther than the chain",
            "at most 0.092200 m",
            "0.203961 m",
            "`mcp`",
        ],
    );
    println!("{msg}");
}

#[test]
fn target_within_reach_but_not_within_the_joint_bounds() {
    // Straight down: the MCP joint stops at -45 deg and the others only flex upwards.
    let t = with(
        "position = [0.0, 0.049, 0.04]",
        "position = [0.0, 0.0, -0.06]",
    );
    let msg = invalid(
        &t,
        "target.position",
        at(&t, "position", "["),
        &[
            "cannot be reached within the joint bounds",
            "inverse kinematics",
            "0.092200 m",
            "bounds_deg",
        ],
    );
    println!("{msg}");
}

#[test]
fn non_finite_target() {
    let t = with(
        "position = [0.0, 0.049, 0.04]",
        "position = [0.0, inf, 0.04]",
    );
    invalid(&t, "target.position", at(&t, "position", "["), &["finite"]);
    let t = with(
        r#"body = "distal""#,
        "body = \"distal\"\npoint = [0.0, nan, 0.0]",
    );
    invalid(&t, "target.point", at(&t, "point", "["), &["finite"]);
}

#[test]
fn target_on_a_missing_body_or_the_base() {
    let t = with(r#"body = "distal""#, r#"body = "tip""#);
    invalid(&t, "target.body", at(&t, "tip", "\"tip\""), &["`tip`"]);
    let t = with(r#"body = "distal""#, r#"body = "base""#);
    invalid(
        &t,
        "target.body",
        at(&t, r#"body = "base""#, "\"base\""),
        &["the base"],
    );
}

#[test]
fn configuration_target_outside_the_bounds() {
    let t = with(
        "position = [0.0, 0.049, 0.04]",
        "configuration_deg = [0.0, 120.0, 30.0]",
    )
    .replace("body = \"distal\"\n", "");
    let msg = invalid(
        &t,
        "target.configuration_deg[1]",
        at(&t, "configuration_deg", "120.0"),
        &["`pip` = 120 deg", "[0, 100] deg"],
    );
    println!("{msg}");
    let t = with(
        "position = [0.0, 0.049, 0.04]",
        "configuration_deg = [0.0, 10.0]",
    )
    .replace("body = \"distal\"\n", "");
    invalid(
        &t,
        "target.configuration_deg",
        at(&t, "configuration_deg", "["),
        &["has 2 angles"],
    );
}

#[test]
fn target_with_both_or_neither_condition() {
    let t = with(
        "position = [0.0, 0.049, 0.04]",
        "position = [0.0, 0.049, 0.04]\nconfiguration_deg = [0.0, 10.0, 10.0]",
    );
    invalid(
        &t,
        "target.configuration_deg",
        at(&t, "configuration_deg", "["),
        &["both"],
    );
    let t = with("position = [0.0, 0.049, 0.04]", "");
    invalid(&t, "target", at(&t, "[target]", "["), &["neither"]);
}

// ---- boundary, criterion, solver ----

#[test]
fn bad_momenta() {
    let t = with(r#"final_momentum = "rest""#, r#"final_momentum = "still""#);
    invalid(
        &t,
        "boundary.final_momentum",
        at(&t, "still", "\"still\""),
        &["`still`", "\"rest\""],
    );
    let t = with(
        r#"final_momentum = "rest""#,
        "final_momentum = [0.0, nan, 0.0]",
    );
    invalid(
        &t,
        "boundary.final_momentum[1]",
        at(&t, "final_momentum", "nan"),
        &["NaN"],
    );
    let t = with(r#"final_momentum = "rest""#, "final_momentum = [0.0]");
    invalid(
        &t,
        "boundary.final_momentum",
        at(&t, "final_momentum", "["),
        &["has 1 entries"],
    );
}

#[test]
fn unknown_criterion_and_zero_weights() {
    let t = with(r#"name = "min_effort""#, r#"name = "min_effrot""#);
    invalid(
        &t,
        "criterion.name",
        at(&t, "min_effrot", "\""),
        &["`min_effrot`", "min_jerk"],
    );
    let t = with(
        r#"name = "min_effort""#,
        "terms = [{ name = \"min_effort\", weight = 0.0 }, { name = \"min_jerk\", weight = 0.0 }]",
    );
    invalid(
        &t,
        "criterion.terms",
        at(&t, "terms", "["),
        &["every weight is zero"],
    );
    let t = with(
        r#"name = "min_effort""#,
        "terms = [{ name = \"min_effort\", weight = -1.0 }]",
    );
    invalid(
        &t,
        "criterion.terms[0].weight",
        at(&t, "terms", "-1.0"),
        &["got -1"],
    );
}

#[test]
fn bad_solver_settings() {
    for v in ["nan", "-1e-8", "0.0"] {
        let t = with("tol = 1e-8", &format!("tol = {v}"));
        invalid(&t, "solver.tol", at(&t, "tol", v), &["positive finite"]);
    }
    let t = with("starts = 8", "starts = 0");
    invalid(&t, "solver.starts", at(&t, "starts", "0"), &["1..10000"]);
    let t = with("starts = 8", "starts = 8\noptions = { mu_init = nan }");
    invalid(
        &t,
        "solver.options.mu_init",
        at(&t, "mu_init", "nan"),
        &["finite"],
    );
}

// ---- positions without the text ----

#[test]
fn convert_without_the_text_names_file_and_field() {
    let t = with("intervals = 50", "intervals = 2");
    let spec: dmocc::scenario::ScenarioFile = toml::from_str(&t).unwrap();
    let e = scenario::convert(spec, FILE).unwrap_err();
    assert_eq!(e.position(), None);
    assert!(
        e.to_string()
            .starts_with("scenarios/x.toml: field `time.intervals`: N = 2"),
        "{e}"
    );
    let e = e.located(&t);
    assert_eq!(e.position(), Some(at(&t, "intervals", "2")));
}

#[test]
fn empty_names_and_repeated_angle_names() {
    let line = base_line(r#"name = "medial""#);
    let t = with(r#"name = "medial""#, r#"name = """#);
    invalid(&t, "bodies[1].name", (line, 8), &["empty"]);
    let line = base_line(r#"name = "dip""#);
    let t = with(r#"name = "dip""#, r#"name = " ""#);
    invalid(&t, "joints[2].name", (line, 8), &["empty"]);
    let t = with(
        "bounds_deg = [0.0, 70.0]",
        "bounds_deg = [0.0, 70.0]\ndof_names = [\"pip\"]",
    );
    invalid(
        &t,
        "joints[2].dof_names[0]",
        at(&t, "dof_names", "\"pip\""),
        &["`pip` is empty or used twice"],
    );
}

#[test]
fn universal_joint_axes_not_orthogonal() {
    let t = with(
        r#"parent = "base""#,
        "parent = \"base\"\nsecond_axis = [1.0, 0.0, 0.0]",
    )
    .replacen(r#"type = "revolute""#, r#"type = "universal""#, 1);
    invalid(
        &t,
        "joints[0].second_axis",
        at(&t, "second_axis", "["),
        &["must be orthogonal"],
    );
    let t = t.replace(
        "second_axis = [1.0, 0.0, 0.0]",
        "second_axis = [0.0, 0.0, 1.0]",
    );
    let s = scenario::parse(&t, FILE).expect("orthogonal axes are fine");
    assert_eq!(s.dof_names, ["mcp_1", "mcp_2", "pip", "dip"]);
}
