//! Hostile input, the command line: exit codes as `dmocc --help` documents them, options
//! a command has no use for refused, `simulate` writing the trajectory up to a failure
//! and refusing a solution of another time step, and torque files with clear messages.
mod hostile_common;
use hostile_common::*;

/// The documented min_torque_change torques as CSV rows (its simulation converges),
/// each field written by `field`.
fn torque_rows(field: impl Fn(f64) -> String) -> String {
    let f =
        dmocc::report::SolutionFile::read(std::path::Path::new(&doc_solution("min_torque_change")))
            .unwrap();
    f.tau
        .iter()
        .map(|r| r.iter().map(|x| field(*x)).collect::<Vec<_>>().join(",") + "\n")
        .collect()
}

fn doc_solution(criterion: &str) -> String {
    format!(
        "{}/docs/index_finger/{criterion}/solution.json",
        env!("CARGO_MANIFEST_DIR")
    )
}

#[test]
fn bad_command_lines_exit_2() {
    let dir = fresh("usage");
    let s = finger_path();
    let s = s.to_str().unwrap();
    let sol = doc_solution("min_effort");
    let cases: Vec<Vec<&str>> = vec![
        vec!["solve", s, "--starts", "0"],
        vec!["solve", s, "--starts", "10001"],
        vec!["solve", s, "--intervals", "1"],
        vec!["solve", s, "--intervals", "-3"],
        vec!["solve", s, "--criterion", "nope"],
        vec!["compare", s, "--criteria", "min_effort,nope"],
        vec!["check", s, "--starts", "3"],
        vec!["check", s, "--quiet"],
        vec!["simulate", s, "--torques", &sol, "--starts", "3"],
        vec!["simulate", s, "--torques", &sol, "--intervals", "20"],
        vec!["sweep", s, "--vary", "T=1:2"],
        vec!["sweep", "--merge", "x", "--vary", "T=1"],
        vec!["solve", s, "--linear-solver", "nope"],
        vec!["solve", s, "--linear-solver", "wsmp"],
    ];
    for args in &cases {
        let o = run_in(&dir, args);
        assert_eq!(code(&o), Some(2), "{args:?}: {}", err(&o));
    }
    // The message names the option given.
    let o = run_in(&dir, &["compare", s, "--criteria", "nope"]);
    assert!(err(&o).contains("--criteria"), "{}", err(&o));
    // --help documents every code used.
    let help = String::from_utf8(run_in(&dir, &["--help"]).stdout).unwrap();
    for c in ["0 ", "1 ", "2 ", "7 ", "8 ", "9 ", "10 ", "130"] {
        assert!(help.contains(&format!("  {c}")), "--help lacks {c}: {help}");
    }
}

#[test]
fn plot_that_cannot_write_exits_9() {
    let dir = fresh("plot_write");
    std::fs::write(dir.join("file"), "not a folder").unwrap();
    let sol = doc_solution("min_effort");
    let o = run_in(&dir, &["plot", &sol, "--out", "file/plots"]);
    assert_eq!(code(&o), Some(9), "{}", err(&o));
}

#[test]
fn simulate_writes_the_trajectory_up_to_a_failure() {
    // The documented min_effort solution: Newton fails at step 12 (the open-loop finger
    // is unstable, see README); the 12 steps before are written with the status.
    let dir = fresh("simulate_failure");
    let s = finger_path();
    let sol = doc_solution("min_effort");
    let o = run_in(
        &dir,
        &[
            "simulate",
            s.to_str().unwrap(),
            "--torques",
            &sol,
            "--out",
            "o",
        ],
    );
    assert_eq!(code(&o), Some(9), "{}", err(&o));
    let status = std::fs::read_to_string(dir.join("o/status.txt")).unwrap();
    assert!(status.starts_with("failed"), "{status}");
    let step: usize = status
        .split("at step ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|k| k.parse().ok())
        .expect("the failing step");
    let csv = std::fs::read_to_string(dir.join("o/trajectory.csv")).unwrap();
    // A header and the nodes t_0 .. t_step.
    assert_eq!(csv.lines().count(), step + 2, "{csv}");
    // The rows are finite and end at t_step (the first step from rest has a second
    // root, see README, so the prefix need not follow the solution).
    let f = dmocc::report::SolutionFile::read(std::path::Path::new(&sol)).unwrap();
    for row in csv.lines().skip(1) {
        let t: f64 = row.split(',').next().unwrap().parse().unwrap();
        assert!(t <= step as f64 * f.dt + 1e-12, "{row}");
        for v in row.split(',').filter(|v| !v.is_empty()) {
            assert!(v.parse::<f64>().unwrap().is_finite(), "{row}");
        }
    }
}

#[test]
fn simulate_refuses_a_solution_of_another_time_step() {
    let dir = fresh("simulate_dt");
    let text = finger(&[("duration = 1.0", "duration = 1.5")]);
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let sol = doc_solution("min_torque_change");
    let o = run_in(
        &dir,
        &["simulate", "s.toml", "--torques", &sol, "--out", "o"],
    );
    assert_eq!(code(&o), Some(1), "{}", err(&o));
    assert!(err(&o).contains("field `dt`"), "{}", err(&o));
    assert!(!dir.join("o").exists());
}

#[test]
fn torque_files_get_precise_messages() {
    let dir = fresh("torque_csv");
    let s = finger_path();
    let s = s.to_str().unwrap();
    let cases = [
        ("0,0,0\n0,NaN,0\n", "line 2, field 2", "not a finite torque"),
        ("0,0,0\n0,0\n", "line 2", "2 values"),
        ("0,0,0\n0,x,0\n", "line 2, field 2", "`x` is not a number"),
        ("", "no torque rows", "fix:"),
    ];
    for (k, (text, at, what)) in cases.iter().enumerate() {
        let file = format!("t{k}.csv");
        std::fs::write(dir.join(&file), text).unwrap();
        let o = run_in(&dir, &["simulate", s, "--torques", &file, "--out", "o"]);
        let e = err(&o);
        assert_eq!(code(&o), Some(1), "{text:?}: {e}");
        assert!(e.contains(at) && e.contains(what), "{text:?}: {e}");
    }
    // A header, comments and quoted fields are fine: 10 steps of zero torque.
    let ok = "# the min_torque_change torques\n\"tau_mcp\",\"tau_pip\",\"tau_dip\"\n".to_string()
        + &torque_rows(|x| format!("\" {x}\" ")).replace('\n', " # a comment\n");
    std::fs::write(dir.join("ok.csv"), ok).unwrap();
    let o = run_in(&dir, &["simulate", s, "--torques", "ok.csv", "--out", "o"]);
    assert_eq!(code(&o), Some(0), "{}", err(&o));
    let csv = std::fs::read_to_string(dir.join("o/trajectory.csv")).unwrap();
    assert_eq!(csv.lines().count(), 52);
}

#[test]
fn trajectory_header_is_valid_csv_with_units() {
    // A degree of freedom named with a comma and a quote.
    let dir = fresh("csv_header");
    let text = finger(&[(
        "bounds_deg = [-45.0, 45.0]",
        "bounds_deg = [-45.0, 45.0]\ndof_names = [\"a,b \\\"c\\\"\"]",
    )]);
    std::fs::write(dir.join("s.toml"), text).unwrap();
    std::fs::write(dir.join("t.csv"), torque_rows(|x| x.to_string())).unwrap();
    let o = run_in(
        &dir,
        &["simulate", "s.toml", "--torques", "t.csv", "--out", "o"],
    );
    assert_eq!(code(&o), Some(0), "{}", err(&o));
    let csv = std::fs::read_to_string(dir.join("o/trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("t,\"a,b \"\"c\"\"_rad\",pip_rad,dip_rad,\"tau_a,b \"\"c\"\"_Nm\""),
        "{header}"
    );
    // RFC 4180: splitting outside quotes gives the width of the rows.
    let mut width = 1;
    let mut quoted = false;
    for c in header.chars() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => width += 1,
            _ => {}
        }
    }
    let row = csv.lines().nth(1).unwrap();
    assert_eq!(width, row.split(',').count(), "{header}\n{row}");
}

/// A redundant transcription's solution is not replayed as joint torques (its controls act
/// on the bodies): simulate refuses it with exit 1 and says why, instead of replaying a
/// different motion with exit 0.
#[test]
fn simulate_refuses_a_redundant_solutions_controls() {
    let dir = fresh("simulate_redundant");
    let scenario = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios/free_body_reorientation.toml");
    let s = scenario.to_str().unwrap();
    let o = run_in(
        &dir,
        &["solve", s, "--intervals", "10", "--quiet", "--out", "o"],
    );
    assert!(dir.join("o/solution.json").exists(), "{}", err(&o));
    let o = run_in(
        &dir,
        &[
            "simulate",
            s,
            "--torques",
            "o/solution.json",
            "--out",
            "sim",
        ],
    );
    assert_eq!(code(&o), Some(1), "{}", err(&o));
    assert!(
        err(&o).contains("transcription = \"redundant\""),
        "{}",
        err(&o)
    );
    assert!(!dir.join("sim").exists());
}

/// A run-time linear solver whose library the dynamic loader cannot find (no HSL, no
/// Pardiso on this machine unless LD_LIBRARY_PATH names one) is refused before Ipopt,
/// by `check` as well as `solve`, naming the field, the library and the fix; Ipopt
/// itself would only report an invalid option (exit 9) after building the problem.
#[test]
fn a_linear_solver_that_cannot_be_loaded_is_refused_before_ipopt() {
    let dir = fresh("linear_solver");
    for (solver, library) in [
        ("ma57", "libhsl.so"),
        ("ma97", "libhsl.so"),
        ("pardiso", "libpardiso.so"),
    ] {
        let line = format!("linear_solver = \"{solver}\"\n");
        let in_solver = finger(&[("[solver]\n", &format!("[solver]\n{line}"))]);
        let in_options = finger(&[(
            "[report]\n",
            &format!("[solver.options]\n{line}\n[report]\n"),
        )]);
        for (table, text) in [("[solver]", in_solver), ("[solver.options]", in_options)] {
            let file = dir.join(format!("{solver}.toml"));
            std::fs::write(&file, text).unwrap();
            let f = file.to_str().unwrap();
            for cmd in ["check", "solve"] {
                let o = run_in(&dir, &[cmd, f]);
                let e = err(&o);
                assert_eq!(code(&o), Some(1), "{cmd} {table} {solver}: {e}");
                assert!(e.contains("linear_solver") && e.contains(library), "{e}");
                assert!(e.contains("mumps") && e.contains(f), "{e}");
            }
        }
        let o = run_in(
            &dir,
            &[
                "solve",
                finger_path().to_str().unwrap(),
                "--linear-solver",
                solver,
            ],
        );
        assert_eq!(code(&o), Some(1), "--linear-solver {solver}: {}", err(&o));
        assert!(err(&o).contains(library), "{}", err(&o));
    }
}

/// `plot` of muscle-driven solution files draws their muscle figures as `compare` does
/// (one series per muscle), beside the general ones.
#[test]
fn plot_draws_the_muscle_figures_of_muscle_solutions() {
    let dir = fresh("plot_muscles");
    let sol = format!(
        "{}/docs/index_finger_muscles/min_excitation/solution.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let out = dir.join("out");
    let o = run_in(&dir, &["plot", &sol, "--out", out.to_str().unwrap()]);
    assert_eq!(code(&o), Some(0), "{}", err(&o));
    for stem in [
        "muscle_activations",
        "muscle_excitations",
        "muscle_forces",
        "muscle_fibre_lengths",
        "muscle_fibre_velocities",
    ] {
        let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
        for muscle in ["FDP", "FDS", "EDC", "EIP", "LUM", "UI"] {
            assert!(svg.contains(muscle), "{stem} lacks {muscle}");
        }
        assert!(out.join(format!("{stem}.png")).exists(), "{stem}.png");
    }
}

/// `linear_solver` given in both `[solver]` and `[solver.options]` is a conflict (as
/// tol, max_iter and print_level are), named with the fix.
#[test]
fn a_linear_solver_given_twice_is_a_conflict() {
    let dir = fresh("linear_solver_twice");
    let text = finger(&[
        ("[solver]\n", "[solver]\nlinear_solver = \"mumps\"\n"),
        (
            "[report]\n",
            "[solver.options]\nlinear_solver = \"dmocc\"\n\n[report]\n",
        ),
    ]);
    let file = dir.join("twice.toml");
    std::fs::write(&file, text).unwrap();
    let o = run_in(&dir, &["check", file.to_str().unwrap()]);
    assert_eq!(code(&o), Some(1), "{}", err(&o));
    assert!(
        err(&o).contains("solver.options.linear_solver") && err(&o).contains("conflicts"),
        "{}",
        err(&o)
    );
}

#[test]
fn a_closed_stdout_and_stderr_lose_the_text_not_the_run() {
    // `dmocc solve ... 2>&1 | head -0`: both streams are a pipe whose reader has gone.
    // Before, the first eprintln! panicked (exit 101) after the solve.
    let dir = fresh("closed_pipes");
    let scenario = format!("{}/scenarios/two_link_arm.toml", env!("CARGO_MANIFEST_DIR"));
    let out = dir.join("out");
    for command in ["solve", "compare"] {
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_dmocc"))
            .args([command, scenario.as_str(), "--starts", "1", "--out"])
            .arg(out.join(command))
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        drop(child.stderr.take());
        let status = child.wait().unwrap();
        let written = files_below(&out.join(command));
        println!("{command}: {status}, {} files", written.len());
        assert_eq!(status.code(), Some(0), "{command}");
        assert!(
            written.iter().any(|p| p.ends_with("solution.json")),
            "{command}: {written:?}"
        );
    }
}

/// The muscle-driven index finger with `(from, to)` text replacements applied (each once).
fn muscle_finger(replacements: &[(&str, &str)]) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios/index_finger_muscles.toml");
    let mut text = std::fs::read_to_string(path).unwrap();
    for (from, to) in replacements {
        assert!(text.contains(from), "the scenario has no `{from}`");
        text = text.replacen(from, to, 1);
    }
    text
}

/// A muscle-driven solve exits with the torque-driven solve's codes: a problem that
/// cannot be posed (a scale outside the representable range, a transcription the joints'
/// bounds rule out) is bad input, exit 1, located at its field with the fix (it was exit 8,
/// an evaluation error); a solve that fails exits with its Ipopt status (5 at the
/// iteration limit) and writes its last iterate.
#[test]
fn muscle_driven_failures_exit_with_the_torque_driven_codes() {
    let dir = fresh("muscle_exit_codes");
    let cases = [
        (
            muscle_finger(&[("density = 1100.0", "density = 1e150")]),
            "bodies[0].density",
            "1e150",
            "the reference torque is ",
        ),
        (
            muscle_finger(&[
                ("bounds_deg = [-45.0, 45.0]", "bounds_deg = [-45.0, 190.0]"),
                (
                    "starts = 1\n",
                    "starts = 1\ntranscription = \"redundant\"\n",
                ),
            ]),
            "solver.transcription",
            "\"redundant\"",
            "the redundant transcription of a muscle-driven problem reads the joint angles",
        ),
    ];
    for (k, (text, field, value, what)) in cases.iter().enumerate() {
        let file = format!("m{k}.toml");
        std::fs::write(dir.join(&file), text).unwrap();
        let at = text.find(value).expect("the value is in the text");
        let line = text[..at].matches('\n').count() + 1;
        let column = at - text[..at].rfind('\n').map_or(0, |i| i + 1) + 1;
        for criterion in [None, Some("min_activation")] {
            let mut cmd = vec!["solve", &file, "--quiet", "--intervals", "10", "--out", "o"];
            cmd.extend(criterion.map(|c| ["--criterion", c]).into_iter().flatten());
            let o = run_in(&dir, &cmd);
            let e = err(&o);
            assert_eq!(code(&o), Some(1), "{cmd:?}: {e}");
            assert!(
                e.contains(&format!("{file}:{line}:{column}: field `{field}`: {what}"))
                    && e.contains("(fix: "),
                "{cmd:?}: expected {file}:{line}:{column}, `{field}` and a fix: {e}"
            );
        }
    }
    // compare: the torque-driven skeleton solves (min_effort), the muscle criterion is bad
    // input; exit 1 as a torque-driven comparison with a criterion that cannot be posed.
    let o = run_in(
        &dir,
        &[
            "compare",
            "m1.toml",
            "--criteria",
            "min_effort,min_excitation",
            "--quiet",
            "--intervals",
            "10",
            "--out",
            "c",
        ],
    );
    let e = err(&o);
    assert_eq!(code(&o), Some(1), "{e}");
    assert!(
        e.contains("error: min_excitation: m1.toml:") && e.contains("`solver.transcription`"),
        "{e}"
    );
    // A solve that stops at Ipopt's iteration limit: exit 5, its iterate written.
    let file = "max_iter.toml";
    std::fs::write(
        dir.join(file),
        muscle_finger(&[("max_iter = 3000", "max_iter = 2")]),
    )
    .unwrap();
    let o = run_in(
        &dir,
        &[
            "solve",
            file,
            "--quiet",
            "--intervals",
            "10",
            "--out",
            "limit",
        ],
    );
    assert_eq!(code(&o), Some(5), "{}", err(&o));
    let written = std::fs::read_to_string(dir.join("limit/solution.json")).unwrap();
    assert!(
        written.contains("Maximum_Iterations_Exceeded"),
        "{}",
        &written[..written.len().min(400)]
    );
}
