//! `dmocc solve --write-nlp` (the scaled NLP at the start, for the CasADi peer): its start,
//! objective and rows agree with what `--write-guess` writes through other code paths
//! (the guess's trajectory, its criterion values and its residuals), on a torque-driven
//! and on the muscle-driven scenario (there with `--write-timings` too).
use serde_json::Value;
use std::path::Path;
use std::process::Command;

const EXE: &str = env!("CARGO_BIN_EXE_dmocc");

/// Runs `dmocc solve` on the two-link arm with both dumps; returns (guess, nlp).
fn dumps(name: &str, criterion: &str) -> (Value, Value) {
    let (guess, nlp, _) = dumps_of("two_link_arm", name, criterion, 12, &[]);
    (guess, nlp)
}

/// Runs `dmocc solve` on `scenarios/SCENARIO.toml` at N intervals with `--write-guess`,
/// `--write-nlp` and `extra`; returns (guess, nlp, the output folder).
fn dumps_of(
    scenario: &str,
    name: &str,
    criterion: &str,
    intervals: usize,
    extra: &[&str],
) -> (Value, Value, std::path::PathBuf) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("cli_write_nlp_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(EXE)
        .arg("solve")
        .arg(format!(
            "{}/scenarios/{scenario}.toml",
            env!("CARGO_MANIFEST_DIR")
        ))
        .args(["--criterion", criterion, "--intervals"])
        .arg(intervals.to_string())
        .args(["--starts", "1"])
        .args([
            "--jobs",
            "1",
            "--write-guess",
            "--write-nlp",
            "--quiet",
            "--out",
        ])
        .arg(&dir)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let read = |f: &str| -> Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join(f)).unwrap()).unwrap()
    };
    (read("guess.json"), read("nlp_start.json"), dir)
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(f64::MIN_POSITIVE)
}

#[test]
fn the_scaled_start_is_the_guess_and_its_objective_the_criterion() {
    let (guess, nlp) = dumps("ke", "min_kinetic_energy");
    let x0 = floats(&nlp["x0"]);
    let d = floats(&nlp["variable_factors"]);
    // x~_0 = d x_0 with x_0 = (u_1..u_N, tau_0..tau_{N-1}) of the guess.
    let mut x = Vec::new();
    for un in guess["u"].as_array().unwrap().iter().skip(1) {
        x.extend(floats(un));
    }
    for tn in guess["tau"].as_array().unwrap() {
        x.extend(floats(tn));
    }
    assert_eq!(x.len(), x0.len());
    for (i, (xs, (x, d))) in x0.iter().zip(x.iter().zip(&d)).enumerate() {
        assert!(
            close(xs / d, *x, 1e-15) || (xs - x * d).abs() < 1e-300,
            "x[{i}]"
        );
    }
    // f~(x~_0) = s_f J(x_0), J from the guess's criterion table.
    let j = guess["criteria"]["min_kinetic_energy"].as_f64().unwrap();
    let f0 = nlp["f0"].as_f64().unwrap();
    let s_f = nlp["objective_factor"].as_f64().unwrap();
    assert!(j > 0.0 && close(f0, s_f * j, 1e-12), "{f0} vs {}", s_f * j);
}

#[test]
fn the_scaled_rows_at_the_start_unscale_to_the_residuals() {
    let (guess, nlp) = dumps("tc", "min_torque_change");
    let g0 = floats(&nlp["g0"]);
    let s_r = floats(&nlp["row_factors"]);
    assert_eq!(g0.len(), nlp["constraints"].as_u64().unwrap() as usize);
    let mut del = 0.0f64;
    let mut groups = std::collections::HashMap::new();
    for group in nlp["row_groups"].as_array().unwrap() {
        let (first, count) = (group[0].as_u64().unwrap(), group[1].as_u64().unwrap());
        let kind = group[2].as_str().unwrap().to_string();
        let rows = first as usize..(first + count) as usize;
        let amax = rows.map(|r| (g0[r] / s_r[r]).abs()).fold(0.0, f64::max);
        if kind == "del" {
            del = del.max(amax);
        } else {
            groups.insert(kind, amax);
        }
    }
    let r = &guess["residuals"];
    let del_max = r["del_max"].as_f64().unwrap();
    assert!(
        del_max > 0.0 && close(del, del_max, 1e-12),
        "{del} vs {del_max}"
    );
    for (kind, field) in [
        ("initial_momentum", "initial_momentum"),
        ("final_momentum", "final_momentum"),
    ] {
        let want = r[field].as_f64().unwrap();
        assert!(
            close(groups[kind], want, 1e-12),
            "{kind}: {} vs {want}",
            groups[kind]
        );
    }
    // The per-step rows: -Delta <= u_{n+1} - u_n <= Delta, unscaled, with Delta = 30 deg.
    let lower = &nlp["g_lower"];
    let step_first = nlp["row_groups"]
        .as_array()
        .unwrap()
        .iter()
        .find(|g| g[2] == "step")
        .expect("the arm has per-step rows")[0]
        .as_u64()
        .unwrap() as usize;
    let delta = -lower[step_first].as_f64().unwrap();
    assert!(close(delta, 30f64.to_radians(), 1e-15), "{delta}");
}

/// The muscle-driven finger (min_activation, N = 10): nlp_start.json is the muscle NLP of
/// the muscle solve's start. Its sizes are the layout's (u, tau, a_0..a_N, e_0..e_{N-1};
/// the skeleton's rows, then N d torque rows, N M activation rows, M initial rows), x~_0 is
/// guess.json's start unscaled (d = 1), its tau_n the net torque that the library's muscle
/// set gives along u_n and a_n and that guess.json's midpoint forces give (F_m times the
/// moment arms, another code path), the muscle rows replayed from x~_0 by the library's
/// muscle set and activation dynamics equal g~, the DEL rows unscale to guess.json's
/// residual, f~ = s_f J with J = dt sum a_{n+1/2}^2 from x~_0 and
/// s_f = 1/max(J, max |dJ/dx|), and the row factors are 1/tau_ref, dt and 1.
/// timings.json holds the solve's time of solution.json and its callbacks' counts.
#[test]
fn the_muscle_nlp_is_the_start_and_its_rows_replay() {
    let (guess, nlp, dir) = dumps_of(
        "index_finger_muscles",
        "muscles",
        "min_activation",
        10,
        &["--write-timings"],
    );
    let (n, d, mm) = (10usize, 3usize, 6usize);
    let layout = &nlp["muscles"];
    assert_eq!(layout["count"], mm);
    assert_eq!(layout["base_variables"], 2 * d * n);
    let base_rows = layout["base_rows"].as_u64().unwrap() as usize;
    // The skeleton's rows: DEL at n = 1..N-1, pi_0, pi_N, the target's y and z.
    assert_eq!(base_rows, d * (n - 1) + 2 * d + 2);
    let (nx, ng) = (2 * d * n + (2 * n + 1) * mm, base_rows + n * (d + mm) + mm);
    assert_eq!(nlp["variables"], nx);
    assert_eq!(nlp["constraints"], ng);
    let x0 = floats(&nlp["x0"]);
    let g0 = floats(&nlp["g0"]);
    let s_r = floats(&nlp["row_factors"]);
    assert_eq!((x0.len(), g0.len(), s_r.len()), (nx, ng, ng));
    assert!(floats(&nlp["variable_factors"]).iter().all(|&v| v == 1.0));
    // The row groups tile the rows in order, the muscle groups last.
    let groups: Vec<(usize, usize, String)> = nlp["row_groups"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| {
            (
                g[0].as_u64().unwrap() as usize,
                g[1].as_u64().unwrap() as usize,
                g[2].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let mut next = 0;
    for (first, count, _) in &groups {
        assert_eq!(*first, next, "{groups:?}");
        next += count;
    }
    assert_eq!(next, ng);
    let tail: Vec<(usize, &str)> = groups[groups.len() - 3..]
        .iter()
        .map(|(_, c, k)| (*c, k.as_str()))
        .collect();
    assert_eq!(
        tail,
        [
            (n * d, "torque"),
            (n * mm, "activation"),
            (mm, "initial_activation")
        ]
    );
    // x~_0 = (u_1..u_N, tau, a, e) of guess.json.
    let rows = |key: &str| -> Vec<Vec<f64>> {
        guess[key].as_array().unwrap().iter().map(floats).collect()
    };
    let (u, tau, a, e) = (rows("u"), rows("tau"), rows("a"), rows("e"));
    let flat: Vec<f64> = u[1..]
        .iter()
        .chain(&tau)
        .chain(&a)
        .chain(&e)
        .flatten()
        .copied()
        .collect();
    assert_eq!(flat, x0);
    assert!(a.iter().chain(&e).flatten().all(|&v| v == 0.05));
    // tau_n: the library's net muscle torque along the start, and sum_m r_m F_m of
    // guess.json's midpoint forces.
    let set = dmocc::actuation::finger::index_finger_muscles();
    let dt = guess["dt"].as_f64().unwrap();
    let force = rows("muscle_force");
    for k in 0..n {
        let q = set.interval_net_force(&u[k], &u[k + 1], &a[k], &a[k + 1], dt);
        for j in 0..d {
            assert!(close(tau[k][j], q[j], 1e-14), "tau[{k}][{j}]");
            let by_forces: f64 = (0..mm)
                .map(|m| dmocc::actuation::finger::INDEX_FINGER_MUSCLES[m].4[j] * force[k][m])
                .sum();
            assert!(close(tau[k][j], by_forces, 1e-12), "F . r [{k}][{j}]");
        }
    }
    assert!(tau.iter().flatten().any(|t| t.abs() > 1e-3), "{tau:?}");
    // The muscle rows replayed at x~_0.
    let tau_ref = nlp["scaling"]["reference_torque"].as_f64().unwrap();
    for k in 0..n {
        let q = set.interval_net_force(&u[k], &u[k + 1], &a[k], &a[k + 1], dt);
        for j in 0..d {
            let r = base_rows + k * d + j;
            assert_eq!(s_r[r], 1.0 / tau_ref);
            assert!(
                (g0[r] - s_r[r] * (tau[k][j] - q[j])).abs() < 1e-14,
                "row {r}"
            );
        }
        for m in 0..mm {
            let r = base_rows + n * d + k * mm + m;
            assert_eq!(s_r[r], dt);
            let want = dt
                * set
                    .activation
                    .midpoint_residual(dt, a[k][m], a[k + 1][m], e[k][m]);
            assert_eq!(g0[r], want, "row {r}");
        }
    }
    let initial = base_rows + n * (d + mm);
    for (m, (a0, e0)) in a[0].iter().zip(&e[0]).enumerate() {
        assert_eq!((s_r[initial + m], g0[initial + m]), (1.0, a0 - e0));
    }
    // The DEL rows unscale to guess.json's residual (checks::residuals).
    let (first, count, _) = groups.iter().find(|g| g.2 == "del").unwrap();
    let dynamics = nlp["scaling"]["dynamics"].as_f64().unwrap();
    let del = (*first..first + count)
        .map(|r| {
            assert_eq!(s_r[r], dynamics);
            (g0[r] / s_r[r]).abs()
        })
        .fold(0.0, f64::max);
    let del_max = guess["residuals"]["del_max"].as_f64().unwrap();
    assert!(
        del > 0.0 && close(del, del_max, 1e-12),
        "{del} vs {del_max}"
    );
    // f~ = s_f J, J = dt sum_n sum_m a_{n+1/2}^2; s_f = 1/max(J, max |dJ/dx|).
    let mut j = 0.0;
    let mut grad = vec![vec![0.0f64; mm]; n + 1];
    for k in 0..n {
        for (m, (a0, a1)) in a[k].iter().zip(&a[k + 1]).enumerate() {
            let mid = 0.5 * (a0 + a1);
            j += dt * mid * mid;
            // d(dt mid^2)/da_{k,m} = d(dt mid^2)/da_{k+1,m} = dt mid.
            grad[k][m] += dt * mid;
            grad[k + 1][m] += dt * mid;
        }
    }
    let s_f = nlp["objective_factor"].as_f64().unwrap();
    let f_ref = grad.iter().flatten().fold(j, |acc, g| acc.max(g.abs()));
    assert!(close(s_f, 1.0 / f_ref, 1e-14), "{s_f} vs {}", 1.0 / f_ref);
    assert!(close(nlp["f0"].as_f64().unwrap(), s_f * j, 1e-14));
    let criterion = guess["criteria"]["min_activation"].as_f64().unwrap();
    assert!(close(criterion, j, 1e-14), "{criterion} vs {j}");
    // timings.json: the solution's solve time, every callback called.
    let read = |f: &str| -> Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join(f)).unwrap()).unwrap()
    };
    let (timings, solution) = (read("timings.json"), read("solution.json"));
    assert_eq!(solution["status"], "Solve_Succeeded");
    assert_eq!(timings["solve_seconds"], solution["solve_seconds"]);
    let iterations = solution["iterations"].as_u64().unwrap();
    for cb in ["f", "grad_f", "g", "jac_g", "h"] {
        let calls = timings["callbacks"][cb][0].as_u64().unwrap();
        assert!(
            calls >= iterations,
            "{cb}: {calls} calls, {iterations} iterations"
        );
    }
    let total = timings["callback_seconds"].as_f64().unwrap();
    assert!(total > 0.0 && total <= timings["solve_seconds"].as_f64().unwrap());
}

/// `--write-nlp` writes the reduced transcription's NLP only (the one the CasADi peer
/// builds): with `solver.transcription` redundant or multipliers it is a bad command line
/// (exit 2), located at the field with the fix, before anything is written or solved.
#[test]
fn another_transcription_is_refused_with_the_field_and_the_fix() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_write_nlp_refused");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = |name: &str| {
        std::fs::read_to_string(format!(
            "{}/scenarios/{name}.toml",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap()
    };
    let multipliers = scenario("index_finger").replacen(
        "[solver]\n",
        "[solver]\ntranscription = \"multipliers\"\n",
        1,
    );
    let muscles_redundant = scenario("index_finger_muscles").replacen(
        "[solver]\n",
        "[solver]\ntranscription = \"redundant\"\n",
        1,
    );
    for (file, text, kind) in [
        (
            "redundant.toml",
            scenario("free_body_reorientation"),
            "redundant",
        ),
        ("multipliers.toml", multipliers, "multipliers"),
        ("muscles_redundant.toml", muscles_redundant, "redundant"),
    ] {
        let value = format!("transcription = \"{kind}\"");
        let at = text.find(&value).expect("the file sets the transcription") + 16;
        let line = text[..at].matches('\n').count() + 1;
        let column = at - text[..at].rfind('\n').map_or(0, |i| i + 1) + 1;
        let path = dir.join(file);
        std::fs::write(&path, &text).unwrap();
        let out_dir = dir.join(format!("out_{file}"));
        let out = Command::new(EXE)
            .arg("solve")
            .arg(&path)
            .args(["--intervals", "8", "--write-nlp", "--quiet", "--out"])
            .arg(&out_dir)
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{kind}: {e}");
        let at = format!(
            "{}:{line}:{column}: field `solver.transcription`",
            path.display()
        );
        assert!(e.contains(&at), "{kind}: expected {at}: {e}");
        assert!(
            e.contains(&format!("transcription = \"{kind}\""))
                && e.contains(
                    "--write-nlp writes the reduced NLP only; set transcription = \"reduced\" or drop --write-nlp"
                ),
            "{kind}: {e}"
        );
        assert!(!out_dir.exists(), "{kind}: nothing is written");
    }
}

/// A timings.json that cannot be written (a directory in its place) ends the run with
/// exit 9 and its message, after the solve's solution.json and trajectory.csv are written:
/// on a torque-driven and on the muscle-driven scenario, and no temporary file is left.
#[test]
fn a_failed_timings_write_keeps_the_solution() {
    for (scenario, criterion, n) in [
        ("two_link_arm", "min_effort", "12"),
        ("index_finger_muscles", "min_activation", "6"),
    ] {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("cli_write_nlp_timings_blocked_{scenario}"));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("timings.json")).unwrap();
        let out = Command::new(EXE)
            .arg("solve")
            .arg(format!(
                "{}/scenarios/{scenario}.toml",
                env!("CARGO_MANIFEST_DIR")
            ))
            .args(["--criterion", criterion, "--intervals", n, "--starts", "1"])
            .args(["--jobs", "1", "--write-timings", "--quiet", "--out"])
            .arg(&dir)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(9), "{scenario}: {stderr}");
        assert!(stderr.contains("timings.json"), "{scenario}: {stderr}");
        let sol: Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("solution.json")).unwrap())
                .unwrap();
        assert_eq!(sol["status"], "Solve_Succeeded", "{scenario}");
        assert!(dir.join("trajectory.csv").is_file(), "{scenario}");
        let leftovers: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
            .collect();
        assert!(leftovers.is_empty(), "{scenario}: {leftovers:?}");
    }
}
