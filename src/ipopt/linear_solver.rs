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
    fn dlerror() -> *const c_char;
}

/// `RTLD_LAZY` of glibc's `<dlfcn.h>`.
const RTLD_LAZY: c_int = 1;

/// The shared library and the routines Ipopt 3.11's loader takes from it for a run-time
/// linear solver (for the HSL solvers also MC19, Ipopt's default `linear_system_scaling`
/// when HSL is loaded), or `None` for one built in (`mumps`, `dmocc`).
fn run_time_library(name: &str) -> Option<(&'static str, &'static [&'static str])> {
    const MC19: &str = "mc19ad_";
    match name {
        "ma27" => Some((
            "libhsl.so",
            &["ma27id_", "ma27ad_", "ma27bd_", "ma27cd_", MC19],
        )),
        "ma57" => Some((
            "libhsl.so",
            &["ma57id_", "ma57ad_", "ma57bd_", "ma57cd_", "ma57ed_", MC19],
        )),
        "ma77" => Some((
            "libhsl.so",
            &[
                "ma77_default_control_d",
                "ma77_open_d",
                "ma77_input_vars_d",
                "ma77_input_reals_d",
                "ma77_analyse_d",
                "ma77_factor_d",
                "ma77_factor_solve_d",
                "ma77_solve_d",
                "ma77_finalise_d",
                MC19,
            ],
        )),
        "ma86" => Some((
            "libhsl.so",
            &[
                "ma86_default_control_d",
                "ma86_analyse_d",
                "ma86_factor_d",
                "ma86_factor_solve_d",
                "ma86_solve_d",
                "ma86_finalise_d",
                "mc68_default_control_i",
                "mc68_order_i",
                MC19,
            ],
        )),
        "ma97" => Some((
            "libhsl.so",
            &[
                "ma97_default_control_d",
                "ma97_analyse_d",
                "ma97_factor_d",
                "ma97_factor_solve_d",
                "ma97_solve_d",
                "ma97_finalise_d",
                MC19,
            ],
        )),
        "pardiso" => Some(("libpardiso.so", &["pardisoinit", "pardiso"])),
        _ => None,
    }
}

/// The spellings of a routine's symbol the loader may meet (as given, without the
/// trailing underscore, in capitals with and without it).
fn spellings(symbol: &str) -> Vec<String> {
    let bare = symbol.trim_end_matches('_');
    vec![
        symbol.to_string(),
        bare.to_string(),
        symbol.to_uppercase(),
        bare.to_uppercase(),
    ]
}

/// Opens the shared library `file` as the dynamic loader finds it (LD_LIBRARY_PATH, the
/// cache, the system paths): `Err` with the loader's reason, or the routines of `symbols`
/// it lacks.
fn loadable(file: &str, symbols: &[&str]) -> Result<(), String> {
    let path = CString::new(file).map_err(|e| e.to_string())?;
    // SAFETY: dlopen/dlsym/dlerror/dlclose with valid NUL-terminated strings; the
    // handle is closed before return, no symbol is called, and dlerror's message is
    // copied before any other dl* call.
    unsafe {
        let handle = dlopen(path.as_ptr(), RTLD_LAZY);
        if handle.is_null() {
            let why = dlerror();
            let why = if why.is_null() {
                "not found".to_string()
            } else {
                std::ffi::CStr::from_ptr(why).to_string_lossy().into_owned()
            };
            return Err(why);
        }
        let missing: Vec<&str> = symbols
            .iter()
            .filter(|s| {
                !spellings(s).iter().any(|name| {
                    CString::new(name.as_str())
                        .map(|c| !dlsym(handle, c.as_ptr()).is_null())
                        .unwrap_or(false)
                })
            })
            .copied()
            .collect();
        dlclose(handle);
        if missing.is_empty() {
            Ok(())
        } else {
            Err(format!("it lacks {}", missing.join(", ")))
        }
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
        Some((file, symbols)) => loadable(file, symbols).map_err(|why| {
            format!(
                "`{name}` needs {file} with its routines, which the dynamic loader cannot \
                 give ({why}; Debian's Ipopt has only MUMPS built in); install it and put \
                 its folder on LD_LIBRARY_PATH, or use `mumps` or `dmocc`"
            )
        }),
        None => Ok(()),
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
