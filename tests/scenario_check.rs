//! `dmocc check SCENARIO`: the model summary for a good file (exit 0), and exit code 1
//! with a message naming the field for a bad one, in particular an unreachable target.
use std::path::PathBuf;
use std::process::Command;

fn write(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dmocc_scenario_check_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn check(path: &std::path::Path) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_dmocc"))
        .arg("check")
        .arg(path)
        .output()
        .expect("run dmocc check");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).to_string(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

fn base() -> String {
    std::fs::read_to_string("scenarios/index_finger.toml").unwrap()
}

#[test]
fn the_index_finger_summary() {
    let (code, out, err) = check(std::path::Path::new("scenarios/index_finger.toml"));
    assert_eq!(code, 0, "{out}\n{err}");
    for w in [
        "proximal",
        "mass 1.610380e-2 kg",
        "principal inertia J",
        "mcp      revolute about [1, 0, 0]",
        "degrees of freedom 3 (mcp, pip, dip)",
        "NLP: 300 variables, 155 constraints, 1647 Jacobian nonzeros, 891 Hessian nonzeros",
        "reachable within the joint bounds",
        "reach of the chain 0.092200 m",
    ] {
        assert!(out.contains(w), "{w:?} missing from:\n{out}");
    }
}

#[test]
fn a_target_out_of_reach_exits_with_1_and_the_reach_figure() {
    let text = base().replace(
        "position = [0.0, 0.049, 0.04]",
        "position = [0.0, 0.3, 0.0]",
    );
    let path = write("far.toml", &text);
    let (code, out, err) = check(&path);
    assert_eq!(code, 1, "{out}\n{err}");
    assert!(err.contains("field `target.position`"), "{err}");
    assert!(err.contains("at most 0.092200 m"), "{err}");
    assert!(err.contains(&format!("{}:", path.display())), "{err}");
}

#[test]
fn a_target_outside_the_joint_bounds_exits_with_1() {
    let text = base().replace(
        "position = [0.0, 0.049, 0.04]",
        "position = [0.0, 0.0, -0.06]",
    );
    let path = write("bounds.toml", &text);
    let (code, out, err) = check(&path);
    assert_eq!(code, 1, "{out}\n{err}");
    assert!(err.contains("field `target.position`"), "{err}");
    assert!(
        err.contains("cannot be reached within the joint bounds"),
        "{err}"
    );
    assert!(err.contains("reach is 0.092200 m"), "{err}");
}

#[test]
fn a_bad_field_exits_with_1_and_its_position() {
    let text = base().replace("radius = 0.0090", "radius = -0.009");
    let path = write("radius.toml", &text);
    let (code, _, err) = check(&path);
    assert_eq!(code, 1);
    assert!(
        err.contains(&format!(
            "{}:19:56: field `bodies[1].shape.radius`",
            path.display()
        )),
        "{err}"
    );
}
