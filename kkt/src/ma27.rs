//! The MA27 calling sequence (HSL's MA27, 1993 specification) on slices.
//!
//! - `MA27ID(ICNTL, CNTL)`: default controls. CNTL(1) = 0.1 is the pivot
//!   threshold `u` (clamped to [0, 0.5]; Ipopt sets its `ma27_pivtol`),
//!   CNTL(3) = 0 the absolute zero-pivot threshold. The printing controls
//!   ICNTL(1..3) are accepted; this library prints nothing.
//! - `MA27AD`: analysis. IFLAG = 0 computes the pivot order (AMD), IFLAG = 1
//!   takes it from IKEEP(., 1). INFO(5), INFO(6): the lengths of `A` and
//!   `IW` the factorisation needs. Errors: INFO(1) = -1 (N < 1), -2 (NZ < 0),
//!   -3 (LIW < 2 NZ + 3 N + 1, INFO(2) the minimum); warning INFO(1) = 1 with
//!   INFO(2) entries out of range (ignored).
//! - `MA27BD`: factorisation of the values in A(1..NZ). INFO(1) = 0, or 3 if
//!   the matrix is rank deficient (INFO(2) the rank), or -3 / -4 if LIW / LA
//!   is too small (INFO(2) the length needed), -1, -2 as above. INFO(15) is
//!   the number of negative eigenvalues, INFO(14) the number of 2x2 pivots.
//!   MAXFRT = N (the length of `W` in MA27CD).
//! - `MA27CD`: solve with the factor in `A`, `IW`; the right-hand side is
//!   overwritten by the solution.

use crate::factor;
use crate::ldl::PivotTests;
use crate::plan;
use crate::workspace;

/// Length of ICNTL.
pub const LICNTL: usize = 30;
/// Length of CNTL.
pub const LCNTL: usize = 5;
/// Length of INFO.
pub const LINFO: usize = 20;

const RELATIVE_ZERO: f64 = 64.0 * f64::EPSILON;

/// MA27ID: sets the default controls.
pub fn init(icntl: &mut [i32], cntl: &mut [f64]) {
    icntl.fill(0);
    icntl[0] = 6;
    icntl[1] = 6;
    icntl[2] = 0;
    cntl.fill(0.0);
    cntl[0] = 0.1;
    cntl[1] = 1.0;
    cntl[2] = 0.0;
}

fn tests(cntl: &[f64]) -> PivotTests {
    let u = if cntl[0].is_nan() {
        0.1
    } else {
        cntl[0].clamp(0.0, 0.5)
    };
    PivotTests {
        u,
        absolute: cntl[2].max(0.0),
        relative: RELATIVE_ZERO,
    }
}

/// Checks N and NZ (INFO(1) = -1, -2); the order as usize.
fn check_sizes(n: i32, nz: i32, info: &mut [i32]) -> Option<usize> {
    info.fill(0);
    if n < 1 {
        info[0] = -1;
        info[1] = n;
        return None;
    }
    if nz < 0 {
        info[0] = -2;
        info[1] = nz;
        return None;
    }
    Some(n as usize)
}

/// The pivot order stored in IKEEP(., 1) (1-based positions), if valid.
fn order_from_ikeep(n: usize, ikeep: &[i32]) -> Option<Vec<usize>> {
    let mut order = vec![usize::MAX; n];
    for (i, &pos) in ikeep[..n].iter().enumerate() {
        let k = usize::try_from(pos).ok()?.checked_sub(1)?;
        if k >= n || order[k] != usize::MAX {
            return None;
        }
        order[k] = i;
    }
    Some(order)
}

fn order_to_ikeep(order: &[usize], ikeep: &mut [i32]) {
    let n = order.len();
    for (k, &i) in order.iter().enumerate() {
        ikeep[i] = k as i32 + 1;
        ikeep[n + k] = i as i32 + 1;
    }
    ikeep[2 * n..3 * n].fill(0);
}

/// Outputs of the analysis besides INFO and IKEEP.
#[derive(Debug, Clone, Copy, Default)]
pub struct Analysis {
    /// NSTEPS: the number of elimination steps (N).
    pub nsteps: i32,
    /// OPS: multiply-adds of the factorisation, `sum_j c_j (c_j + 3) / 2`
    /// for column counts `c_j` of `L`.
    pub ops: f64,
}

/// MA27AD on slices: `irn`, `icn` have NZ entries, `ikeep` 3 N.
#[allow(clippy::too_many_arguments)]
pub fn analyse(
    n: i32,
    irn: &[i32],
    icn: &[i32],
    liw: i32,
    ikeep: &mut [i32],
    iflag: i32,
    info: &mut [i32],
) -> Analysis {
    let nz = irn.len() as i32;
    let Some(n) = check_sizes(n, nz, info) else {
        return Analysis::default();
    };
    let min_liw = 2 * irn.len() + 3 * n + 1;
    if (liw.max(0) as usize) < min_liw {
        info[0] = -3;
        info[1] = min_liw as i32;
        return Analysis::default();
    }
    let given = (iflag == 1).then(|| order_from_ikeep(n, ikeep)).flatten();
    let plan = plan::plan(n, irn, icn, given);
    let (t, tree) = (&plan.triplets, &plan.tree);
    let lnz = tree.lnz();
    order_to_ikeep(&tree.order, ikeep);
    if t.out_of_range > 0 {
        info[0] = 1;
        info[1] = t.out_of_range as i32;
    }
    let la = workspace::la_needed(n, lnz).max(irn.len()) as i32;
    let liw = workspace::liw_needed(n, lnz) as i32;
    info[2] = la;
    info[3] = liw;
    info[4] = la;
    info[5] = liw;
    info[6] = lnz as i32 + n as i32;
    info[7] = liw;
    let ops = (0..tree.len())
        .map(|s| {
            let c = (tree.first[s + 1] - tree.first[s]) as f64;
            let m = c + tree.rows[s].len() as f64;
            c * m * m
        })
        .sum();
    Analysis {
        nsteps: n as i32,
        ops,
    }
}

/// MA27BD on slices: `a` holds the values in its first NZ entries on entry
/// and the factor on exit; `iw` receives the factor's indices. Returns MAXFRT.
#[allow(clippy::too_many_arguments)]
pub fn factorise(
    n: i32,
    irn: &[i32],
    icn: &[i32],
    a: &mut [f64],
    iw: &mut [i32],
    ikeep: &mut [i32],
    cntl: &[f64],
    info: &mut [i32],
) -> i32 {
    let nz = irn.len();
    let Some(n) = check_sizes(n, nz as i32, info) else {
        return 0;
    };
    if a.len() < nz {
        info[0] = -4;
        info[1] = nz as i32;
        return 0;
    }
    let plan = plan::plan(n, irn, icn, order_from_ikeep(n, ikeep));
    order_to_ikeep(&plan.tree.order, ikeep);
    factor::with_storage(|st| {
        factor::factorize_in(&plan.triplets, &plan.tree, &a[..nz], tests(cntl), st);
        let b = &st.factor.blocks;
        let lnz = b.li.len();
        let (la, liw) = (workspace::la_needed(n, lnz), workspace::liw_needed(n, lnz));
        if iw.len() < liw {
            info[0] = -3;
            info[1] = liw as i32;
            return 0;
        }
        if a.len() < la {
            info[0] = -4;
            info[1] = la as i32;
            return 0;
        }
        workspace::store(b, &st.scaling.s, a, iw);
        if b.rank < n {
            info[0] = 3;
            info[1] = b.rank as i32;
        }
        info[8] = la as i32;
        info[9] = liw as i32;
        info[13] = b.two_by_two as i32;
        info[14] = b.negative as i32;
        n as i32
    })
}

/// MA27CD on slices: solves with the factor in `a`, `iw`; `w` has N entries.
/// Returns false (and leaves `rhs` alone) if the arrays hold no factor.
pub fn solve(n: i32, a: &[f64], iw: &[i32], w: &mut [f64], rhs: &mut [f64]) -> bool {
    let Ok(n) = usize::try_from(n) else {
        return false;
    };
    match workspace::load(n, a, iw) {
        Some(stored) if w.len() >= n && rhs.len() >= n => {
            stored.solve(&mut rhs[..n], &mut w[..n]);
            true
        }
        _ => false,
    }
}
