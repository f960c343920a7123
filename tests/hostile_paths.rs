//! Hostile input, output paths: whatever the scenario's name or criterion weights, the
//! default output stays under `out/` with short file names, and no temporary file is
//! left behind when a write fails.
mod hostile_common;
use hostile_common::*;

#[test]
fn names_never_escape_the_output_folder() {
    for (k, name) in ["/tmp/dmocc_absname", "../../x", "..", ".", "a/../../b", ""]
        .iter()
        .enumerate()
    {
        let root = fresh(&format!("names_{k}"));
        let work = root.join("a/b");
        std::fs::create_dir_all(&work).unwrap();
        let text = finger(&[("name = \"index_finger\"", &format!("name = {name:?}"))]);
        std::fs::write(work.join("s.toml"), text).unwrap();
        for cmd in [
            vec![
                "solve",
                "s.toml",
                "--intervals",
                "10",
                "--starts",
                "1",
                "--quiet",
            ],
            vec!["simulate", "s.toml", "--torques", "t.csv"],
        ] {
            std::fs::write(work.join("t.csv"), "0,0,0\n".repeat(10)).unwrap();
            let o = run_in(&work, &cmd);
            assert!(code(&o).is_some(), "{name:?} {cmd:?}: {}", err(&o));
        }
        // Everything written is below a/b/out: nothing in a/, the root, or /tmp.
        let written: Vec<_> = files_below(&root)
            .into_iter()
            .filter(|p| !p.ends_with("s.toml") && !p.ends_with("t.csv"))
            .collect();
        assert!(!written.is_empty(), "{name:?}: nothing written");
        for p in &written {
            assert!(
                p.starts_with(work.join("out")),
                "{name:?} wrote {}",
                p.display()
            );
        }
        assert!(!std::path::Path::new("/tmp/dmocc_absname").exists());
    }
}

#[test]
fn long_weighted_criteria_give_short_folder_names() {
    let root = fresh("long_names");
    let w = "0.123456789012345678901234567890";
    let terms = format!(
        "terms = [{{ name = \"min_effort\", weight = {w} }}, {{ name = \"min_torque_change\", weight = {w} }}, {{ name = \"min_kinetic_energy\", weight = {w} }}]"
    );
    let text = finger(&[("name = \"min_effort\"", &terms)]);
    std::fs::write(root.join("s.toml"), text).unwrap();
    let o = run_in(
        &root,
        &[
            "solve",
            "s.toml",
            "--intervals",
            "10",
            "--starts",
            "1",
            "--quiet",
        ],
    );
    assert!(matches!(code(&o), Some(0 | 3 | 5 | 6)), "{}", err(&o));
    let files = files_below(&root.join("out"));
    assert!(files.iter().any(|p| p.ends_with("solution.json")));
    for p in files {
        for c in p.strip_prefix(&root).unwrap().components() {
            assert!(c.as_os_str().len() <= 64, "{}", p.display());
        }
    }
}

#[test]
fn failed_writes_leave_no_temporary_files() {
    let root = fresh("tmp_files");
    std::fs::write(root.join("s.toml"), finger(&[])).unwrap();
    // solution.json is a directory: the rename fails.
    std::fs::create_dir_all(root.join("o/solution.json")).unwrap();
    let o = run_in(
        &root,
        &[
            "solve",
            "s.toml",
            "--intervals",
            "10",
            "--starts",
            "1",
            "--quiet",
            "--out",
            "o",
        ],
    );
    assert_eq!(code(&o), Some(9), "{}", err(&o));
    let left: Vec<_> = files_below(&root)
        .into_iter()
        .filter(|p| p.to_string_lossy().contains(".tmp"))
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}
