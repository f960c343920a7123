//! `linear_solver = "dmocc"`: dmocc's own KKT solver (crate `dmocc-kkt`)
//! inside the system's Ipopt.
//!
//! Debian's Ipopt 3.11.9 is built with the HSL loader: for
//! `linear_solver = ma27` it calls the MA27 routines through function
//! pointers, which it fills by opening `libhsl.so` only when
//! `LSL_isMA27available()` says they are unset. `LSL_setMA27`, exported by
//! `libipopt.so`, sets them; dmocc passes the entry points of
//! `dmocc_kkt::ffi` that are linked into this program, so no file is
//! searched for, nothing on the system changes and a real `libhsl.so` is
//! never opened for a dmocc solve. Before a solve with `linear_solver =
//! ma27` (the real HSL) the pointers are reset with `LSL_unloadHSL`, so
//! that Ipopt loads the user's HSL as usual. Both happen under the solve
//! lock, so the two never mix within one solve.

use std::ffi::CString;
use std::os::raw::{c_char, c_int, c_void};
use std::sync::atomic::{AtomicBool, Ordering};

use dmocc_kkt::ffi::{self, Ma27Ad, Ma27Bd, Ma27Cd, Ma27Id};

use super::settings::OptionValue;

/// The value of `linear_solver` that selects dmocc's solver.
pub const DMOCC: &str = "dmocc";

/// The values of `linear_solver` dmocc accepts: `mumps` (built into
/// Debian's Ipopt), `dmocc`, and the solvers Ipopt's loader opens at run
/// time (`ma27` ... `ma97` from `libhsl.so`, `pardiso` from
/// `libpardiso.so`), which [`availability`] checks before a solve.
/// (Debian's Ipopt has no WSMP, and a `custom` solver needs Ipopt's C++
/// interface, so neither is offered.)
pub const LINEAR_SOLVERS: &[&str] = &[
    "mumps", DMOCC, "ma27", "ma57", "ma77", "ma86", "ma97", "pardiso",
];

extern "C" {
    fn LSL_setMA27(ma27ad: Ma27Ad, ma27bd: Ma27Bd, ma27cd: Ma27Cd, ma27id: Ma27Id);
    fn LSL_unloadHSL() -> c_int;
    fn dlopen(filename: *const c_char, flags: c_int) -> *mut c_void;
    fn dlsym(handle: *mut c_void, symbol: *const c_char) -> *mut c_void;
    fn dlclose(handle: *mut c_void) -> c_int;
}

/// `RTLD_LAZY` of glibc's `<dlfcn.h>`.
const RTLD_LAZY: c_int = 1;

/// The shared library and the entry point Ipopt's loader needs for a
/// run-time linear solver, or `None` for one built in (`mumps`, `dmocc`).
fn run_time_library(name: &str) -> Option<(&'static str, &'static str)> {
    match name {
        "ma27" => Some(("libhsl.so", "ma27ad_")),
        "ma57" => Some(("libhsl.so", "ma57ad_")),
        "ma77" => Some(("libhsl.so", "ma77_analyse_d")),
        "ma86" => Some(("libhsl.so", "ma86_factor_d")),
        "ma97" => Some(("libhsl.so", "ma97_factor_d")),
        "pardiso" => Some(("libpardiso.so", "pardiso")),
        _ => None,
    }
}

/// Whether `symbol` can be found in the shared library `file` as the
/// dynamic loader finds it (LD_LIBRARY_PATH, the cache, the system paths).
fn loadable(file: &str, symbol: &str) -> bool {
    let (Ok(file), Ok(symbol)) = (CString::new(file), CString::new(symbol)) else {
        return false;
    };
    // SAFETY: dlopen/dlsym/dlclose with valid NUL-terminated strings; the
    // handle is closed before return and no symbol is called.
    unsafe {
        let handle = dlopen(file.as_ptr(), RTLD_LAZY);
        if handle.is_null() {
            return false;
        }
        let found = !dlsym(handle, symbol.as_ptr()).is_null();
        dlclose(handle);
        found
    }
}

/// Checks that Ipopt will find the linear solver `name` before a solve:
/// `Err` with the reason and the fix when it is not one of
/// [`LINEAR_SOLVERS`], or when its shared library (or the routine in it)
/// cannot be loaded, which Ipopt would report only as an invalid option.
pub fn availability(name: &str) -> Result<(), String> {
    if !LINEAR_SOLVERS.contains(&name) {
        return Err(format!(
            "`{name}` is not a linear solver; use one of {}",
            LINEAR_SOLVERS.join(", ")
        ));
    }
    match run_time_library(name) {
        Some((file, symbol)) if !loadable(file, symbol) => Err(format!(
            "`{name}` needs {file} with `{symbol}`, which the dynamic loader does not find \
             (Debian's Ipopt has only MUMPS built in); install it and put its folder on \
             LD_LIBRARY_PATH, or use `mumps` or `dmocc`"
        )),
        _ => Ok(()),
    }
}

/// Whether Ipopt's MA27 pointers are ours.
static INSTALLED: AtomicBool = AtomicBool::new(false);

fn install() {
    // SAFETY: LSL_setMA27 only stores the four pointers in the loader's
    // globals; the functions have exactly the C signatures of MA27's
    // routines that the loader declares (ma27ad_t, ...). Called under the
    // solve lock, so no solve reads the pointers meanwhile.
    unsafe { LSL_setMA27(ffi::ma27ad, ffi::ma27bd, ffi::ma27cd, ffi::ma27id) };
    INSTALLED.store(true, Ordering::SeqCst);
}

fn uninstall() {
    if INSTALLED.swap(false, Ordering::SeqCst) {
        // SAFETY: LSL_unloadHSL resets the pointers to NULL and closes the
        // library handle only if the loader opened one (it did not for ours).
        // Called under the solve lock.
        unsafe { LSL_unloadHSL() };
    }
}

/// Prepares Ipopt's linear solver for the options of one solve (called
/// under the solve lock, after all options are known): a `linear_solver =
/// "dmocc"` becomes `ma27` with dmocc's routines installed and MC19 scaling
/// off (it would need HSL); a `linear_solver = "ma27"` gets Ipopt's own
/// HSL loading back.
pub(crate) fn prepare(options: &mut Vec<(String, OptionValue)>) {
    let chosen = options.iter().rev().find_map(|(name, value)| match value {
        OptionValue::Str(s) if name == "linear_solver" => Some(s.clone()),
        _ => None,
    });
    match chosen.as_deref() {
        Some(DMOCC) => {
            for (name, value) in options.iter_mut() {
                if name == "linear_solver" {
                    *value = OptionValue::from("ma27");
                }
            }
            if !options.iter().any(|(n, _)| n == "linear_system_scaling") {
                options.push(("linear_system_scaling".into(), "none".into()));
            }
            install();
        }
        Some("ma27") => uninstall(),
        _ => {}
    }
}
