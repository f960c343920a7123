//! Hostile input, scenario files: fixed-length arrays of any other length, fields a joint
//! type does not use, Ipopt options Ipopt refuses, conflicting settings, files that are
//! not regular or too large, and problems that cannot be posed: each is an error with the
//! file, line, column and field, found by `check` as by `solve`.
mod hostile_common;
use dmocc::scenario::{self, ScenarioError};
use hostile_common::*;

/// Parses the finger with the replacements; the error it must give.
fn refused(replacements: &[(&str, &str)]) -> ScenarioError {
    let text = finger(replacements);
    match scenario::parse(&text, "x.toml") {
        Ok(_) => panic!("accepted: {replacements:?}"),
        Err(e) => e,
    }
}

#[test]
fn every_fixed_length_array_has_exactly_its_length() {
    // (field path, replacement) for every fixed-length field, one element too many and
    // one too few.
    let cases: &[(&str, &str, &str)] = &[
        ("gravity", "gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, 0.0, -9.81, 1.0]"),
        ("gravity", "gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, -9.81]"),
        ("joints[0].axis", "axis = [1.0, 0.0, 0.0]", "axis = [1.0, 0.0, 0.0, 7.0]"),
        ("joints[0].axis", "axis = [1.0, 0.0, 0.0]", "axis = [1.0]"),
        ("controls.torque_bounds", "torque_bounds = [-1.0, 1.0]", "torque_bounds = [-1.0, 1.0, 3.0]"),
        ("target.position", "position = [0.0, 0.049, 0.04]", "position = [0.0, 0.049, 0.04, 0.0]"),
        ("joints[0].parent_point", "bounds_deg = [-45.0, 45.0]", "bounds_deg = [-45.0, 45.0]\nparent_point = [0, 0, 0, 0]"),
        ("joints[0].child_point", "bounds_deg = [-45.0, 45.0]", "bounds_deg = [-45.0, 45.0]\nchild_point = [0, 0]"),
        ("target.point", "body = \"distal\"", "body = \"distal\"\npoint = [0, 0.0184, 0, 0]"),
        ("bodies[0].shape.size", "shape = { type = \"cylinder\", length = 0.0466, radius = 0.0100 }", "shape = { type = \"box\", size = [0.01, 0.0466, 0.01, 0.01] }"),
        ("bodies[0].shape.centre_of_mass", "shape = { type = \"cylinder\", length = 0.0466, radius = 0.0100 }", "shape = { type = \"given\", centre_of_mass = [0, 0.02, 0, 0], inertia = [[1e-6, 0, 0], [0, 1e-6, 0], [0, 0, 1e-6]] }\nmass = 0.01"),
        ("bodies[0].shape.inertia", "shape = { type = \"cylinder\", length = 0.0466, radius = 0.0100 }", "shape = { type = \"given\", centre_of_mass = [0, 0.02, 0], inertia = [[1e-6, 0, 0], [0, 1e-6, 0, 0], [0, 0, 1e-6]] }\nmass = 0.01"),
    ];
    for (field, from, to) in cases {
        let e = refused(&[(from, to)]);
        let msg = e.to_string();
        assert!(e.position().is_some(), "{field}: no line/column: {msg}");
        // The field, or (inside an inline table such as a shape) the table holding it.
        assert!(
            !e.field().is_empty() && field.starts_with(e.field()),
            "{field}: {msg}"
        );
        assert!(
            msg.contains("invalid length") && msg.contains("numbers"),
            "{field}: {msg}"
        );
    }
    // The right lengths still pass.
    scenario::parse(&finger(&[]), "x.toml").unwrap();
}

#[test]
fn fields_a_joint_type_does_not_use_are_errors() {
    let cases: &[(&str, &str, &str)] = &[
        (
            "joints[0].second_axis",
            "axis = [1.0, 0.0, 0.0]",
            "axis = [1.0, 0.0, 0.0]\nsecond_axis = [0.0, 0.0, 1.0]",
        ),
        (
            "joints[0].axis",
            "type = \"revolute\"",
            "type = \"spherical\"",
        ),
    ];
    for (field, from, to) in cases {
        let e = refused(&[(from, to)]);
        assert_eq!(e.field(), *field, "{e}");
        assert!(
            e.position().is_some() && e.to_string().contains("has no use"),
            "{e}"
        );
    }
    let fixed = finger(&[
        ("type = \"revolute\"", "type = \"fixed\""),
        ("axis = [1.0, 0.0, 0.0]", ""),
    ]);
    let e = scenario::parse(&fixed, "x.toml").unwrap_err();
    assert_eq!(e.field(), "joints[0].bounds_deg", "{e}");
}

#[test]
fn ipopt_options_are_checked_against_ipopt() {
    for (entry, field) in [
        ("not_an_option = 3", "solver.options.not_an_option"),
        ("mu_strategy = \"sideways\"", "solver.options.mu_strategy"),
        ("max_cpu_time = \"soon\"", "solver.options.max_cpu_time"),
        ("mu_init = -1.0", "solver.options.mu_init"),
        // Options that make Ipopt write or read files outside the output folder.
        (
            "output_file = \"/tmp/escape.txt\"",
            "solver.options.output_file",
        ),
        (
            "option_file_name = \"../ipopt.opt\"",
            "solver.options.option_file_name",
        ),
    ] {
        let text = format!("{}\n[solver.options]\n{entry}\n", finger(&[]));
        let e = scenario::parse(&text, "x.toml").unwrap_err();
        assert_eq!(e.field(), field, "{e}");
        assert!(e.position().is_some(), "{e}");
    }
    // Options Ipopt takes pass, an integer for a numeric option included.
    let good = format!(
        "{}\n[solver.options]\nmu_init = 1\nlinear_solver = \"mumps\"\n",
        finger(&[])
    );
    scenario::parse(&good, "x.toml").unwrap();
    // `check` finds them and exits 1, as `solve` does.
    let dir = fresh("options");
    let bad = format!("{}\n[solver.options]\nnot_an_option = 3\n", finger(&[]));
    std::fs::write(dir.join("s.toml"), bad).unwrap();
    for cmd in [
        vec!["check", "s.toml"],
        vec!["solve", "s.toml", "--quiet", "--out", "o"],
    ] {
        let o = run_in(&dir, &cmd);
        assert_eq!(code(&o), Some(1), "{cmd:?}: {}", err(&o));
        assert!(
            err(&o).contains("s.toml:") && err(&o).contains("not_an_option"),
            "{}",
            err(&o)
        );
    }
}

#[test]
fn ipopt_says_nothing_on_stdout_while_options_are_checked() {
    // Ipopt prints "Tried to set Option: ..." (and the option's documentation) on stdout
    // for an option it rejects, before any print_level holds; the probe of
    // [solver.options] captures it, and dmocc's message, with Ipopt's reason, goes to
    // stderr with the file:line:column of the option.
    let dir = fresh("options_stdout");
    let ipopt_text = [
        "Tried to set",
        "is not a valid setting",
        "###",
        "Check the option documentation",
    ];
    for (k, (entry, field, reason)) in [
        (
            "not_an_option = 3",
            "solver.options.not_an_option",
            "Tried to set Option: not_an_option. It is not a valid option.",
        ),
        (
            "mu_init = -1.0",
            "solver.options.mu_init",
            "is not a valid setting for Option: mu_init",
        ),
        (
            "mu_strategy = \"sideways\"",
            "solver.options.mu_strategy",
            "is not a valid setting for Option: mu_strategy",
        ),
        (
            "max_soc = 2.5",
            "solver.options.max_soc",
            "It is a valid option, but it is of type Integer, not of type Number.",
        ),
    ]
    .iter()
    .enumerate()
    {
        let file = format!("bad{k}.toml");
        let text = format!("{}\n[solver.options]\n{entry}\n", finger(&[]));
        std::fs::write(dir.join(&file), &text).unwrap();
        let o = run_in(&dir, &["check", &file]);
        let (out, e) = (String::from_utf8_lossy(&o.stdout), err(&o));
        assert_eq!(code(&o), Some(1), "{entry}: {e}");
        for t in ipopt_text {
            assert!(!out.contains(t), "{entry}: Ipopt's `{t}` on stdout: {out}");
        }
        let line = text.lines().count();
        assert!(
            e.contains(&format!("{file}:{line}:")) && e.contains(&format!("field `{field}`")),
            "{entry}: {e}"
        );
        assert!(e.contains(reason) && e.contains("(Ipopt: "), "{entry}: {e}");
        assert_eq!(e.lines().count(), 1, "{entry}: one line: {e}");
    }
    // An integer for a numeric option is retried as a number and taken: check and solve
    // succeed with nothing of Ipopt's on stdout.
    let text = format!("{}\n[solver.options]\nmu_init = 1\n", finger(&[]));
    std::fs::write(dir.join("good.toml"), &text).unwrap();
    for cmd in [
        vec!["check", "good.toml"],
        vec![
            "solve",
            "good.toml",
            "--quiet",
            "--intervals",
            "10",
            "--starts",
            "1",
            "--out",
            "o",
        ],
    ] {
        let o = run_in(&dir, &cmd);
        let out = String::from_utf8_lossy(&o.stdout);
        assert_ne!(code(&o), Some(1), "{cmd:?}: {}", err(&o));
        for t in ipopt_text {
            assert!(!out.contains(t), "{cmd:?}: Ipopt's `{t}` on stdout: {out}");
        }
        assert!(!err(&o).contains("Tried to set"), "{cmd:?}: {}", err(&o));
    }
    // The library's error carries the reason too.
    let e = scenario::parse(
        &format!("{}\n[solver.options]\nnot_an_option = 3\n", finger(&[])),
        "x.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("(Ipopt: Tried to set Option: not_an_option."),
        "{e}"
    );
}

#[test]
fn a_setting_given_twice_is_an_error() {
    // The scenario has `[solver] max_iter = 3000`.
    let text = format!("{}\n[solver.options]\nmax_iter = 5\n", finger(&[]));
    let e = scenario::parse(&text, "x.toml").expect_err("max_iter twice");
    assert_eq!(e.field(), "solver.options.max_iter", "{e}");
    assert!(
        e.position().is_some() && e.to_string().contains("conflicts"),
        "{e}"
    );
}

#[test]
fn only_bounded_regular_files_are_read() {
    let dir = fresh("files");
    let fifo = dir.join("fifo.toml");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    let mut paths = vec![std::path::PathBuf::from("/dev/zero"), dir.clone()];
    if made.is_ok_and(|s| s.success()) {
        paths.push(fifo);
    }
    // One byte over the limit (a sparse file: no disk used).
    let huge = dir.join("huge.toml");
    let f = std::fs::File::create(&huge).unwrap();
    f.set_len(scenario::input::SCENARIO_LIMIT + 1).unwrap();
    paths.push(huge);
    for p in &paths {
        let e = scenario::load(p).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("fix:"), "{}: {msg}", p.display());
        let o = run_in(&dir, &["check", p.to_str().unwrap()]);
        assert_eq!(code(&o), Some(1), "{}: {}", p.display(), err(&o));
    }
    // A byte-order mark is not an error.
    let bom = dir.join("bom.toml");
    std::fs::write(&bom, format!("\u{feff}{}", finger(&[]))).unwrap();
    scenario::load(&bom).unwrap();
}

#[test]
fn a_long_one_line_array_with_an_error_is_located() {
    // 200,000 numbers on one line and one string among them (the search for table
    // headers was quadratic in the line length).
    let mut list: Vec<String> = (0..200_000).map(|i| format!("{i}.5")).collect();
    list[150_000] = "\"x\"".into();
    let text = finger(&[(
        "initial_momentum = \"rest\"",
        &format!("initial_momentum = [{}]", list.join(", ")),
    )]);
    let e = scenario::parse(&text, "x.toml").unwrap_err();
    assert!(e.position().is_some(), "{e}");
}

#[test]
fn problems_that_cannot_be_posed_are_located_input_errors() {
    let dir = fresh("unposable");
    let cases = [
        (
            finger(&[("position = [0.0, 0.049, 0.04]", "position = [5e-10, 0.049, 0.04]")]),
            "target.position",
        ),
        (
            format!(
                "{}\n[[path_constraints]]\nbody = \"distal\"\nnormal = [1.0, 0.0, 0.0]\noffset = 0.01\n",
                finger(&[])
            ),
            "path_constraints[0]",
        ),
    ];
    for (k, (text, field)) in cases.iter().enumerate() {
        let file = format!("s{k}.toml");
        std::fs::write(dir.join(&file), text).unwrap();
        for cmd in [
            vec!["check", file.as_str()],
            vec![
                "solve",
                file.as_str(),
                "--quiet",
                "--intervals",
                "10",
                "--out",
                "o",
            ],
        ] {
            let o = run_in(&dir, &cmd);
            let e = err(&o);
            assert_eq!(code(&o), Some(1), "{cmd:?}: {e}");
            assert!(e.contains(&format!("field `{field}`")), "{cmd:?}: {e}");
            let at = format!("{file}:");
            let rest = &e[e.find(&at).expect("file named") + at.len()..];
            let mut parts = rest.splitn(3, ':');
            let line: usize = parts.next().unwrap().parse().expect("a line");
            let col: usize = parts.next().unwrap().parse().expect("a column");
            assert!(line > 0 && col > 0, "{e}");
        }
    }
}

/// The finger with every body's shape and density replaced (None: kept).
fn finger_bodies(shape: Option<&str>, matter: &str) -> String {
    let mut text = finger(&[]);
    for (from, kind) in [
        ("length = 0.0466, radius = 0.0100", "cylinder"),
        ("length = 0.0272, radius = 0.0090", "cylinder"),
        ("length = 0.0184, radius = 0.0080", "cone"),
    ] {
        if let Some(to) = shape {
            text = text.replacen(
                &format!("{{ type = \"{kind}\", {from} }}"),
                &format!("{{ type = \"{kind}\", {to} }}"),
                1,
            );
        }
    }
    text.replace("density = 1100.0", matter)
}

#[test]
fn scales_out_of_range_are_located_at_the_field_that_sets_them() {
    // The transcription refuses a reference torque or a system size outside SCALE_RANGE
    // ([1e-140, 1e140]); the error names the field that sets it, at its line and column.
    let dir = fresh("scales");
    // A tiny finger (lengths 1e-141 m) posed by a final configuration: its size is out
    // of range at the low end, its torques (m g L = 1e-130 N m) are not.
    let tiny = {
        let t = finger_bodies(Some("length = 1e-141, radius = 1e-142"), "mass = 1e10");
        let t = t.replace(
            "body = \"distal\"                       # the fingertip: the cone's apex (its distal end)\nposition = [0.0, 0.049, 0.04]",
            "configuration_deg = [10.0, 20.0, 30.0]",
        );
        t[..t.find("[report").unwrap()].to_string()
    };
    let cases: Vec<(String, &str, &str, &str)> = vec![
        // (text, field, the text at the field's value, what is out of range)
        (
            finger_bodies(None, "density = 1e-150"),
            "bodies[0].density",
            "1e-150",
            "the reference torque is ",
        ),
        (
            finger_bodies(None, "density = 1e150"),
            "bodies[0].density",
            "1e150",
            "the reference torque is ",
        ),
        // The heaviest body sets the torque.
        (
            finger(&[(
                "radius = 0.0090 }\ndensity = 1100.0",
                "radius = 0.0090 }\ndensity = 1e150",
            )]),
            "bodies[1].density",
            "1e150",
            "the reference torque is ",
        ),
        (
            finger(&[(
                "gravity = [0.0, 0.0, -9.81]",
                "gravity = [0.0, 0.0, -1e300]",
            )]),
            "gravity",
            "[0.0, 0.0, -1e300]",
            "the reference torque is ",
        ),
        (
            finger(&[(
                "bounds_deg = [-45.0, 45.0]",
                "bounds_deg = [-45.0, 45.0]\nstiffness = 1e150",
            )]),
            "joints[0].stiffness",
            "1e150",
            "the reference torque is ",
        ),
        (
            tiny,
            "bodies[2].shape",
            "{ type = \"cone\"",
            "the system's size is 2.25e-141",
        ),
    ];
    for (k, (text, field, value, what)) in cases.iter().enumerate() {
        let file = format!("s{k}.toml");
        std::fs::write(dir.join(&file), text).unwrap();
        let at = text.find(value).expect("the value is in the text");
        let line = text[..at].matches('\n').count() + 1;
        let column = at - text[..at].rfind('\n').map_or(0, |i| i + 1) + 1;
        for cmd in [
            vec!["check", file.as_str()],
            vec!["solve", &file, "--quiet", "--intervals", "10", "--out", "o"],
        ] {
            let o = run_in(&dir, &cmd);
            let e = err(&o);
            assert_eq!(code(&o), Some(1), "{cmd:?}: {e}");
            assert!(
                e.contains(&format!("{file}:{line}:{column}: field `{field}`: {what}")),
                "{cmd:?}: expected {file}:{line}:{column} and `{field}`: {e}"
            );
            assert!(
                e.contains("outside [1e-140, 1e140]") && e.contains("(fix: give "),
                "{cmd:?}: {e}"
            );
        }
    }
    // Just inside the range the tiny finger is accepted (100 times larger: 2.25e-139 m).
    let inside = cases[5]
        .0
        .replace("1e-141", "1e-139")
        .replace("1e-142", "1e-140");
    std::fs::write(dir.join("inside.toml"), inside).unwrap();
    let o = run_in(&dir, &["check", "inside.toml"]);
    assert_eq!(code(&o), Some(0), "{}", err(&o));
}

#[test]
fn a_target_just_beyond_reach_shows_the_difference() {
    // The chain reaches 0.0922 m from the MCP joint along y (outstretched).
    let reach = 0.0466 + 0.0272 + 0.0184;
    let text = finger(&[(
        "position = [0.0, 0.049, 0.04]",
        &format!("position = [0.0, {}, 0.0]", reach + 1e-11),
    )]);
    let e = scenario::parse(&text, "x.toml").unwrap_err().to_string();
    let numbers: Vec<&str> = e.split(' ').filter(|w| w.starts_with("0.0922")).collect();
    assert!(numbers.len() >= 2, "{e}");
    assert_ne!(numbers[0], numbers[1], "{e}");
}
