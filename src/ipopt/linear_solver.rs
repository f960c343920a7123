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

use std::os::raw::c_int;
use std::sync::atomic::{AtomicBool, Ordering};

use dmocc_kkt::ffi::{self, Ma27Ad, Ma27Bd, Ma27Cd, Ma27Id};

use super::settings::OptionValue;

/// The value of `linear_solver` that selects dmocc's solver.
pub const DMOCC: &str = "dmocc";

/// The values of `linear_solver` dmocc accepts: Ipopt 3.11's own names and
/// `dmocc`.
pub const LINEAR_SOLVERS: &[&str] = &[
    "mumps", DMOCC, "ma27", "ma57", "ma77", "ma86", "ma97", "pardiso", "wsmp", "custom",
];

extern "C" {
    fn LSL_setMA27(ma27ad: Ma27Ad, ma27bd: Ma27Bd, ma27cd: Ma27Cd, ma27id: Ma27Id);
    fn LSL_unloadHSL() -> c_int;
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
