//! The Fortran-convention entry points (every argument by reference, as
//! Ipopt's `Ma27TSolverInterface` and the HSL loader call them). The
//! `hsl` member exports them as `ma27id_`, `ma27ad_`, `ma27bd_`, `ma27cd_`;
//! dmocc hands them to Ipopt's loader directly.
//!
//! A panic never crosses the boundary: it becomes INFO(1) = -99 (MA27BD,
//! MA27AD) or a NaN solution (MA27CD), both of which Ipopt treats as a
//! failed linear solve.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::slice;

use crate::ma27;

/// INFO(1) after a caught panic.
pub const PANIC: i32 = -99;

fn len(x: i32) -> usize {
    usize::try_from(x).unwrap_or(0)
}

/// MA27ID: default controls.
///
/// # Safety
/// `icntl` points to 30 integers and `cntl` to 5 doubles, both writable.
pub unsafe extern "C" fn ma27id(icntl: *mut i32, cntl: *mut f64) {
    // SAFETY: the caller guarantees the lengths of MA27's ICNTL and CNTL.
    let (icntl, cntl) = unsafe {
        (
            slice::from_raw_parts_mut(icntl, ma27::LICNTL),
            slice::from_raw_parts_mut(cntl, ma27::LCNTL),
        )
    };
    ma27::init(icntl, cntl);
}

/// MA27AD: analysis (pivot order and the workspace the factor needs).
///
/// # Safety
/// Pointers as in MA27's specification: `irn`, `icn` hold `*nz` entries,
/// `iw` `*liw`, `ikeep` `3 * *n`, `iw1` `2 * *n`, `icntl` 30, `cntl` 5,
/// `info` 20; scalars are valid.
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ma27ad(
    n: *const i32,
    nz: *const i32,
    irn: *const i32,
    icn: *const i32,
    _iw: *mut i32,
    liw: *const i32,
    ikeep: *mut i32,
    _iw1: *mut i32,
    nsteps: *mut i32,
    iflag: *const i32,
    _icntl: *const i32,
    _cntl: *const f64,
    info: *mut i32,
    ops: *mut f64,
) {
    // SAFETY: scalars and arrays as the caller guarantees; slices of length
    // zero are built from a dangling-free pointer only when the length is > 0.
    unsafe {
        let info = slice::from_raw_parts_mut(info, ma27::LINFO);
        let (n, nz) = (*n, *nz);
        let m = len(nz);
        let irn = if m > 0 {
            slice::from_raw_parts(irn, m)
        } else {
            &[]
        };
        let icn = if m > 0 {
            slice::from_raw_parts(icn, m)
        } else {
            &[]
        };
        let ikeep: &mut [i32] = if n > 0 {
            slice::from_raw_parts_mut(ikeep, 3 * len(n))
        } else {
            &mut []
        };
        let (liw, iflag) = (*liw, *iflag);
        let result = catch_unwind(AssertUnwindSafe(|| {
            let mut local = [0i32; ma27::LINFO];
            let a = ma27::analyse(n, irn, icn, liw, ikeep, iflag, &mut local);
            (a, local)
        }));
        match result {
            Ok((a, local)) => {
                info.copy_from_slice(&local);
                *nsteps = a.nsteps;
                *ops = a.ops;
            }
            Err(_) => info[0] = PANIC,
        }
    }
}

/// MA27BD: numerical factorisation.
///
/// # Safety
/// Pointers as in MA27's specification: `irn`, `icn` hold `*nz` entries,
/// `a` `*la` (values in the first `*nz`), `iw` `*liw`, `ikeep` `3 * *n`,
/// `icntl` 30, `cntl` 5, `info` 20; scalars are valid.
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ma27bd(
    n: *const i32,
    nz: *const i32,
    irn: *const i32,
    icn: *const i32,
    a: *mut f64,
    la: *const i32,
    iw: *mut i32,
    liw: *const i32,
    ikeep: *mut i32,
    _nsteps: *const i32,
    maxfrt: *mut i32,
    _iw1: *mut i32,
    _icntl: *const i32,
    cntl: *const f64,
    info: *mut i32,
) {
    // SAFETY: scalars and arrays as the caller guarantees.
    unsafe {
        let info = slice::from_raw_parts_mut(info, ma27::LINFO);
        let (n, nz) = (*n, *nz);
        let m = len(nz);
        let irn = if m > 0 {
            slice::from_raw_parts(irn, m)
        } else {
            &[]
        };
        let icn = if m > 0 {
            slice::from_raw_parts(icn, m)
        } else {
            &[]
        };
        let a: &mut [f64] = if *la > 0 {
            slice::from_raw_parts_mut(a, len(*la))
        } else {
            &mut []
        };
        let iw: &mut [i32] = if *liw > 0 {
            slice::from_raw_parts_mut(iw, len(*liw))
        } else {
            &mut []
        };
        let ikeep: &mut [i32] = if n > 0 {
            slice::from_raw_parts_mut(ikeep, 3 * len(n))
        } else {
            &mut []
        };
        let cntl = slice::from_raw_parts(cntl, ma27::LCNTL);
        let result = catch_unwind(AssertUnwindSafe(|| {
            let mut local = [0i32; ma27::LINFO];
            let f = ma27::factorise(n, irn, icn, a, iw, ikeep, cntl, &mut local);
            (f, local)
        }));
        match result {
            Ok((f, local)) => {
                info.copy_from_slice(&local);
                *maxfrt = f;
            }
            Err(_) => info[0] = PANIC,
        }
    }
}

/// MA27CD: solve; `rhs` is overwritten by the solution.
///
/// # Safety
/// Pointers as in MA27's specification: `a` holds `*la` doubles and `iw`
/// `*liw` integers from a successful MA27BD, `w` `*maxfrt` (>= `*n`) and
/// `rhs` `*n` doubles; scalars are valid.
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ma27cd(
    n: *const i32,
    a: *const f64,
    la: *const i32,
    iw: *const i32,
    liw: *const i32,
    w: *mut f64,
    maxfrt: *const i32,
    rhs: *mut f64,
    _iw1: *mut i32,
    _nsteps: *const i32,
    _icntl: *const i32,
    _cntl: *const f64,
) {
    // SAFETY: scalars and arrays as the caller guarantees.
    unsafe {
        let n = *n;
        if n < 1 {
            return;
        }
        let a = slice::from_raw_parts(a, len(*la));
        let iw = slice::from_raw_parts(iw, len(*liw));
        let w = slice::from_raw_parts_mut(w, len(*maxfrt));
        let rhs = slice::from_raw_parts_mut(rhs, len(n));
        let ok = catch_unwind(AssertUnwindSafe(|| ma27::solve(n, a, iw, w, rhs)));
        if !matches!(ok, Ok(true)) {
            rhs.fill(f64::NAN);
        }
    }
}

/// MA27ID's type, as Ipopt's loader declares it.
pub type Ma27Id = unsafe extern "C" fn(*mut i32, *mut f64);
/// MA27AD's type.
pub type Ma27Ad = unsafe extern "C" fn(
    *const i32,
    *const i32,
    *const i32,
    *const i32,
    *mut i32,
    *const i32,
    *mut i32,
    *mut i32,
    *mut i32,
    *const i32,
    *const i32,
    *const f64,
    *mut i32,
    *mut f64,
);
/// MA27BD's type.
pub type Ma27Bd = unsafe extern "C" fn(
    *const i32,
    *const i32,
    *const i32,
    *const i32,
    *mut f64,
    *const i32,
    *mut i32,
    *const i32,
    *mut i32,
    *const i32,
    *mut i32,
    *mut i32,
    *const i32,
    *const f64,
    *mut i32,
);
/// MA27CD's type.
pub type Ma27Cd = unsafe extern "C" fn(
    *const i32,
    *const f64,
    *const i32,
    *const i32,
    *const i32,
    *mut f64,
    *const i32,
    *mut f64,
    *mut i32,
    *const i32,
    *const i32,
    *const f64,
);
