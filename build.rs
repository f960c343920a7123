//! Build script: finds the system Ipopt (>= 3.11) with pkg-config, checks it
//! with a small C smoke program, and generates the raw bindings of Ipopt's C
//! interface with bindgen.
//!
//! Only `libipopt` is linked: its own dependencies (MUMPS, BLAS, LAPACK, ...)
//! are resolved through the shared library's `DT_NEEDED` entries, because the
//! unversioned `.so` links that `pkg-config --libs ipopt` lists are often not
//! installed. Nothing is ever downloaded.

use std::env;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The command that installs everything this build script needs.
const INSTALL_HINT: &str = "apt-get install -y coinor-libipopt-dev libclang-dev pkg-config";

/// Environment variables read by this script or by the tools it drives.
const ENV_VARS: &[&str] = &[
    "PKG_CONFIG",
    "PKG_CONFIG_PATH",
    "PKG_CONFIG_LIBDIR",
    "PKG_CONFIG_SYSROOT_DIR",
    "LIBCLANG_PATH",
    "CLANG_PATH",
    "BINDGEN_EXTRA_CLANG_ARGS",
    "CC",
    "CFLAGS",
];

/// Functions of `IpStdCInterface.h` that the safe layer uses.
const FUNCTIONS: &[&str] = &[
    "CreateIpoptProblem",
    "FreeIpoptProblem",
    "AddIpoptStrOption",
    "AddIpoptNumOption",
    "AddIpoptIntOption",
    "OpenIpoptOutputFile",
    "SetIpoptProblemScaling",
    "SetIntermediateCallback",
    "IpoptSolve",
];

/// Types of `IpStdCInterface.h` / `IpReturnCodes_inc.h` that the safe layer uses.
const TYPES: &[&str] = &[
    "Index",
    "Number",
    "Int",
    "Bool",
    "IpoptProblem",
    "UserDataPtr",
    "Eval_F_CB",
    "Eval_Grad_F_CB",
    "Eval_G_CB",
    "Eval_Jac_G_CB",
    "Eval_H_CB",
    "Intermediate_CB",
    "ApplicationReturnStatus",
    "AlgorithmMode",
];

/// Stops the build with one message naming what is missing and how to install it.
fn fail(what: &str, detail: &str) -> ! {
    panic!(
        "\n\ndmocc build error: {what}\n\n{detail}\n\nInstall the system dependencies with:\n    {INSTALL_HINT}\n\n"
    );
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=ffi/ipopt.h");
    println!("cargo:rerun-if-changed=ffi/smoke.c");
    for var in ENV_VARS {
        println!("cargo:rerun-if-env-changed={var}");
    }

    let out_dir = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));

    // 1. Locate Ipopt (headers, library directory, version).
    let lib = match pkg_config::Config::new()
        .atleast_version("3.11")
        .cargo_metadata(false)
        .probe("ipopt")
    {
        Ok(lib) => lib,
        Err(e) => fail(
            "Ipopt >= 3.11 was not found by pkg-config (package `ipopt`).",
            &e.to_string(),
        ),
    };

    // 2. Link libipopt only, with the search paths pkg-config reported (only
    //    those that hold libipopt, if any does: the others are for its deps).
    for path in ipopt_link_paths(&lib) {
        println!("cargo:rustc-link-search=native={}", path.display());
    }
    println!("cargo:rustc-link-lib=ipopt");
    println!("cargo:version={}", lib.version);

    // 3. Smoke test: compile, link and run a tiny C program against libipopt.
    smoke_test(&lib, &out_dir);

    // 4. Raw bindings.
    generate_bindings(&lib, &out_dir);
}

/// The `-L` directories of pkg-config that contain a `libipopt.*`, or all of them.
fn ipopt_link_paths(lib: &pkg_config::Library) -> Vec<PathBuf> {
    let holds_ipopt = |dir: &Path| {
        std::fs::read_dir(dir).is_ok_and(|entries| {
            entries
                .flatten()
                .any(|e| e.file_name().to_string_lossy().starts_with("libipopt."))
        })
    };
    let any_holds = lib.link_paths.iter().any(|p| holds_ipopt(p));
    let mut paths: Vec<PathBuf> = Vec::new();
    for path in &lib.link_paths {
        if any_holds && !holds_ipopt(path) {
            continue;
        }
        // `/usr/lib`, `/usr/lib/../lib` and `/lib/../lib` are often one directory.
        let canonical = path.canonicalize().unwrap_or_else(|_| path.clone());
        if !paths.contains(&canonical) {
            paths.push(canonical);
        }
    }
    paths
}

/// A command as text: program and arguments (not the environment).
fn show(cmd: &Command) -> String {
    std::iter::once(cmd.get_program())
        .chain(cmd.get_args())
        .map(|a| a.to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join(" ")
}

/// Compiles `ffi/smoke.c`, links it against `-lipopt` only and runs it.
fn smoke_test(lib: &pkg_config::Library, out_dir: &Path) {
    let mut build = cc::Build::new();
    build
        .file("ffi/smoke.c")
        .cargo_metadata(false)
        .warnings(false)
        .includes(&lib.include_paths);
    for (name, value) in &lib.defines {
        build.define(name, value.as_deref());
    }
    let objects = match build.try_compile_intermediates() {
        Ok(objects) => objects,
        Err(e) => fail(
            "the Ipopt C header could not be compiled (IpStdCInterface.h missing or broken).",
            &e.to_string(),
        ),
    };

    let exe = out_dir.join("ipopt_smoke");
    let compiler = match build.try_get_compiler() {
        Ok(c) => c,
        Err(e) => fail(
            "no C compiler found for the Ipopt smoke test.",
            &e.to_string(),
        ),
    };
    let mut link = compiler.to_command();
    link.args(&objects).arg("-o").arg(&exe);
    for path in ipopt_link_paths(lib) {
        link.arg(format!("-L{}", path.display()));
        link.arg(format!("-Wl,-rpath,{}", path.display()));
    }
    link.arg("-lipopt");
    let output = match link.output() {
        Ok(o) => o,
        Err(e) => fail(
            "the C compiler could not be run to link the Ipopt smoke test.",
            &format!("{}: {e}", show(&link)),
        ),
    };
    if !output.status.success() {
        fail(
            "linking a smoke program against libipopt (-lipopt) failed.",
            &format!(
                "command: {}\n{}",
                show(&link),
                String::from_utf8_lossy(&output.stderr)
            ),
        );
    }

    let run = match Command::new(&exe).output() {
        Ok(o) => o,
        Err(e) => fail(
            "the Ipopt smoke program could not be run.",
            &format!("{}: {e}", exe.display()),
        ),
    };
    if !run.status.success() {
        fail(
            "the Ipopt smoke program (create, solve and free a 1-variable problem) failed.",
            &format!(
                "exit status: {}\nstdout:\n{}\nstderr:\n{}",
                run.status,
                String::from_utf8_lossy(&run.stdout),
                String::from_utf8_lossy(&run.stderr)
            ),
        );
    }
}

/// Runs bindgen on `ffi/ipopt.h` and writes `OUT_DIR/ipopt_bindings.rs`.
fn generate_bindings(lib: &pkg_config::Library, out_dir: &Path) {
    let mut builder = bindgen::Builder::default()
        .header("ffi/ipopt.h")
        .clang_args(
            lib.include_paths
                .iter()
                .map(|p| format!("-I{}", p.display())),
        )
        .constified_enum_module("ApplicationReturnStatus")
        .constified_enum_module("AlgorithmMode")
        .layout_tests(false)
        .parse_callbacks(Box::new(bindgen::CargoCallbacks::new()));
    for (name, value) in &lib.defines {
        builder = builder.clang_arg(match value {
            Some(v) => format!("-D{name}={v}"),
            None => format!("-D{name}"),
        });
    }
    for f in FUNCTIONS {
        builder = builder.allowlist_function(f);
    }
    for t in TYPES {
        builder = builder.allowlist_type(t);
    }

    // bindgen panics when libclang cannot be loaded: turn that into one message.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(move || builder.generate()));
    std::panic::set_hook(hook);
    let bindings = match result {
        Ok(Ok(b)) => b,
        Ok(Err(e)) => fail(
            "bindgen could not generate the Ipopt bindings (is libclang installed?).",
            &e.to_string(),
        ),
        Err(payload) => {
            let msg = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            fail("libclang, needed by bindgen, was not found.", &msg)
        }
    };
    let path = out_dir.join("ipopt_bindings.rs");
    if let Err(e) = bindings.write_to_file(&path) {
        fail(
            "the Ipopt bindings could not be written.",
            &format!("{}: {e}", path.display()),
        );
    }
}
