//! `dmocc solve --write-nlp` (the scaled NLP at the start, for the CasADi peer): its start,
//! objective and rows agree with what `--write-guess` writes through other code paths
//! (the guess's trajectory, its criterion values and its residuals).
use serde_json::Value;
use std::path::Path;
use std::process::Command;

const EXE: &str = env!("CARGO_BIN_EXE_dmocc");

/// Runs `dmocc solve` on the two-link arm with both dumps; returns (guess, nlp).
fn dumps(name: &str, criterion: &str) -> (Value, Value) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("cli_write_nlp_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(EXE)
        .arg("solve")
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/scenarios/two_link_arm.toml"
        ))
        .args([
            "--criterion",
            criterion,
            "--intervals",
            "12",
            "--starts",
            "1",
        ])
        .args([
            "--jobs",
            "1",
            "--write-guess",
            "--write-nlp",
            "--quiet",
            "--out",
        ])
        .arg(&dir)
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
    (read("guess.json"), read("nlp_start.json"))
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
    for (file, text, kind) in [
        (
            "redundant.toml",
            scenario("free_body_reorientation"),
            "redundant",
        ),
        ("multipliers.toml", multipliers, "multipliers"),
    ] {
        let value = format!("transcription = \"{kind}\"");
        let at = text.find(&value).expect("the file sets the transcription") + 16;
        let line = text[..at].matches('\n').count() + 1;
        let column = at - text[..at].rfind('\n').map_or(0, |i| i + 1) + 1;
        let path = dir.join(file);
        std::fs::write(&path, &text).unwrap();
        let out_dir = dir.join(format!("out_{kind}"));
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
