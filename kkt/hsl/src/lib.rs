//! `libhsl.so`: dmocc's KKT solver under HSL MA27's symbol names.
//!
//! Ipopt's HSL loader (`LSL_loadHSL`) opens `libhsl.so` and looks up
//! `ma27id_`, `ma27ad_`, `ma27bd_`, `ma27cd_`; this library answers with
//! the entry points of `dmocc_kkt::ffi`. dmocc itself does not need this
//! file (it hands the same functions to Ipopt in-process); it is for other
//! programs linked against an HSL-loading Ipopt, e.g. with
//! `LD_LIBRARY_PATH=target/release` and `linear_solver ma27`.

use dmocc_kkt::ffi;

/// MA27ID under its Fortran symbol name.
///
/// # Safety
/// As [`ffi::ma27id`].
#[no_mangle]
pub unsafe extern "C" fn ma27id_(icntl: *mut i32, cntl: *mut f64) {
    // SAFETY: forwarded unchanged; the caller upholds ffi::ma27id's contract.
    unsafe { ffi::ma27id(icntl, cntl) }
}

/// MA27AD under its Fortran symbol name.
///
/// # Safety
/// As [`ffi::ma27ad`].
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ma27ad_(
    n: *const i32,
    nz: *const i32,
    irn: *const i32,
    icn: *const i32,
    iw: *mut i32,
    liw: *const i32,
    ikeep: *mut i32,
    iw1: *mut i32,
    nsteps: *mut i32,
    iflag: *const i32,
    icntl: *const i32,
    cntl: *const f64,
    info: *mut i32,
    ops: *mut f64,
) {
    // SAFETY: forwarded unchanged; the caller upholds ffi::ma27ad's contract.
    unsafe {
        ffi::ma27ad(
            n, nz, irn, icn, iw, liw, ikeep, iw1, nsteps, iflag, icntl, cntl, info, ops,
        )
    }
}

/// MA27BD under its Fortran symbol name.
///
/// # Safety
/// As [`ffi::ma27bd`].
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ma27bd_(
    n: *const i32,
    nz: *const i32,
    irn: *const i32,
    icn: *const i32,
    a: *mut f64,
    la: *const i32,
    iw: *mut i32,
    liw: *const i32,
    ikeep: *mut i32,
    nsteps: *const i32,
    maxfrt: *mut i32,
    iw1: *mut i32,
    icntl: *const i32,
    cntl: *const f64,
    info: *mut i32,
) {
    // SAFETY: forwarded unchanged; the caller upholds ffi::ma27bd's contract.
    unsafe {
        ffi::ma27bd(
            n, nz, irn, icn, a, la, iw, liw, ikeep, nsteps, maxfrt, iw1, icntl, cntl, info,
        )
    }
}

/// MA27CD under its Fortran symbol name.
///
/// # Safety
/// As [`ffi::ma27cd`].
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ma27cd_(
    n: *const i32,
    a: *const f64,
    la: *const i32,
    iw: *const i32,
    liw: *const i32,
    w: *mut f64,
    maxfrt: *const i32,
    rhs: *mut f64,
    iw1: *mut i32,
    nsteps: *const i32,
    icntl: *const i32,
    cntl: *const f64,
) {
    // SAFETY: forwarded unchanged; the caller upholds ffi::ma27cd's contract.
    unsafe { ffi::ma27cd(n, a, la, iw, liw, w, maxfrt, rhs, iw1, nsteps, icntl, cntl) }
}
