//! Helpers of the hostile-input suite (`tests/hostile_*.rs`): the binary, fresh folders,
//! the index-finger scenario with replacements, and runs with a deadline.
#![allow(dead_code)]
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The dmocc binary.
pub const EXE: &str = env!("CARGO_BIN_EXE_dmocc");

/// The index-finger scenario file.
pub fn finger_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/index_finger.toml")
}

/// The index-finger scenario with `(from, to)` text replacements applied (each once).
pub fn finger(replacements: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string(finger_path()).unwrap();
    for (from, to) in replacements {
        assert!(text.contains(from), "the scenario has no `{from}`");
        text = text.replacen(from, to, 1);
    }
    text
}

/// A fresh, empty folder for one test.
pub fn fresh(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("hostile_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs dmocc with `args` in the folder `cwd`.
pub fn run_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(EXE)
        .current_dir(cwd)
        .args(args)
        .output()
        .expect("dmocc runs")
}

/// The exit code (None: killed by a signal, e.g. a panic's abort).
pub fn code(o: &Output) -> Option<i32> {
    o.status.code()
}

/// stderr as text.
pub fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Every file below `dir`, recursively.
pub fn files_below(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        if let Ok(entries) = std::fs::read_dir(&d) {
            for e in entries.flatten() {
                let p = e.path();
                if p.is_dir() {
                    stack.push(p);
                } else {
                    out.push(p);
                }
            }
        }
    }
    out
}
