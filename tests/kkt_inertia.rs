//! dmocc's KKT solver (crate `dmocc-kkt`) through MA27's calling sequence,
//! driven as Ipopt's `Ma27TSolverInterface` drives it: the inertia (INFO(15),
//! the number of negative eigenvalues) against matrices of known inertia,
//! including singular and badly scaled ones; the solution's residual; and
//! the failure paths Ipopt reacts to (IFLAG = 3 singular, -3 / -4 workspace
//! too small, then a successful retry with the length returned in INFO(2)).

use dmocc_kkt::{ma27, workspace};
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A symmetric matrix as 1-based lower-triangle triplets plus its dense form.
struct Sym {
    n: usize,
    irn: Vec<i32>,
    icn: Vec<i32>,
    a: Vec<f64>,
    dense: DMatrix<f64>,
}

impl Sym {
    /// The nonzero lower triangle of `m` (and every diagonal entry, as Ipopt
    /// passes them).
    fn from_dense(m: &DMatrix<f64>) -> Sym {
        let n = m.nrows();
        let (mut irn, mut icn, mut a) = (Vec::new(), Vec::new(), Vec::new());
        for j in 0..n {
            for i in j..n {
                if i == j || m[(i, j)] != 0.0 {
                    irn.push(i as i32 + 1);
                    icn.push(j as i32 + 1);
                    a.push(m[(i, j)]);
                }
            }
        }
        Sym {
            n,
            irn,
            icn,
            a,
            dense: m.clone(),
        }
    }
}

/// What one analysis + factorisation returned.
struct Outcome {
    iflag: i32,
    ierror: i32,
    negative: i32,
    two_by_two: i32,
    a: Vec<f64>,
    iw: Vec<i32>,
}

/// MA27ID, MA27AD, MA27BD with Ipopt's workspace sizes (LIW = 2 (2 NZ +
/// 3 N + 1) for the analysis; LA, LIW = `la_factor`, `liw_factor` times
/// INFO(5), INFO(6) for the factorisation) and Ipopt's pivot tolerance.
fn factorise(s: &Sym, la_factor: f64, liw_factor: f64) -> Outcome {
    let (mut icntl, mut cntl) = ([0i32; 30], [0.0; 5]);
    ma27::init(&mut icntl, &mut cntl);
    cntl[0] = 1e-8;
    let n = s.n as i32;
    let nz = s.a.len();
    let liw0 = (2 * (2 * nz + 3 * s.n + 1)) as i32;
    let mut ikeep = vec![0i32; 3 * s.n];
    let mut info = [0i32; 20];
    ma27::analyse(n, &s.irn, &s.icn, liw0, &mut ikeep, 0, &mut info);
    assert_eq!(info[0], 0, "MA27AD INFO(1)");
    let la = ((la_factor * info[4] as f64) as usize).max(nz);
    let liw = (liw_factor * info[5] as f64) as usize;
    let mut a = vec![0.0; la];
    a[..nz].copy_from_slice(&s.a);
    let mut iw = vec![0i32; liw];
    ma27::factorise(
        n, &s.irn, &s.icn, &mut a, &mut iw, &mut ikeep, &cntl, &mut info,
    );
    Outcome {
        iflag: info[0],
        ierror: info[1],
        negative: info[14],
        two_by_two: info[13],
        a,
        iw,
    }
}

fn eigen_negative(m: &DMatrix<f64>) -> usize {
    m.clone()
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .filter(|&&l| l < 0.0)
        .count()
}

/// `||A x - b||_inf / (||A||_inf ||x||_inf + ||b||_inf)` after MA27CD.
fn solve_residual(s: &Sym, out: &Outcome, rng: &mut ChaCha8Rng) -> f64 {
    let b = DVector::from_fn(s.n, |_, _| rng.random_range(-1.0..1.0));
    let mut x = b.as_slice().to_vec();
    let mut w = vec![0.0; s.n];
    assert!(ma27::solve(s.n as i32, &out.a, &out.iw, &mut w, &mut x));
    let x = DVector::from_vec(x);
    let r = &s.dense * &x - &b;
    r.amax() / (s.dense.amax() * s.n as f64 * x.amax() + b.amax())
}

fn random_orthogonal(n: usize, rng: &mut ChaCha8Rng) -> DMatrix<f64> {
    let m = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
    m.qr().q()
}

#[test]
fn dense_matrices_with_prescribed_eigenvalues() {
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    for (n, neg) in [(1, 0), (1, 1), (5, 2), (20, 0), (20, 20), (30, 7), (40, 19)] {
        let q = random_orthogonal(n, &mut rng);
        let lambda = DVector::from_fn(n, |i, _| {
            let mag = 10f64.powf(rng.random_range(-3.0..3.0));
            if i < neg {
                -mag
            } else {
                mag
            }
        });
        let m = &q * DMatrix::from_diagonal(&lambda) * q.transpose();
        let m = (&m + m.transpose()) * 0.5;
        let s = Sym::from_dense(&m);
        let out = factorise(&s, 5.0, 5.0);
        assert_eq!(out.iflag, 0, "n = {n}");
        assert_eq!(out.negative as usize, neg, "n = {n}");
        let r = solve_residual(&s, &out, &mut rng);
        assert!(r < 1e-12, "n = {n}: residual {r:e}");
    }
}

/// A banded KKT matrix like an OCP's: `[H + sigma I, J^T; J, -delta I]`
/// with `H` tridiagonal in blocks of `b` and `J` coupling consecutive
/// blocks, so the inertia is `(nx, m, 0)` when `H` is positive definite on
/// the null space of `J`.
fn banded_kkt(
    nodes: usize,
    b: usize,
    h_shift: f64,
    delta: f64,
    rng: &mut ChaCha8Rng,
) -> DMatrix<f64> {
    let nx = nodes * b;
    let m = (nodes - 1) * (b / 2);
    let n = nx + m;
    let mut k = DMatrix::zeros(n, n);
    for i in 0..nx {
        k[(i, i)] = h_shift + rng.random_range(0.0..1.0);
        if i + 1 < nx {
            let v = rng.random_range(-0.3..0.3);
            k[(i + 1, i)] = v;
            k[(i, i + 1)] = v;
        }
    }
    for c in 0..m {
        let node = c / (b / 2);
        for j in node * b..(node + 2) * b {
            let v = rng.random_range(-1.0..1.0);
            k[(nx + c, j)] = v;
            k[(j, nx + c)] = v;
        }
        k[(nx + c, nx + c)] = -delta;
    }
    k
}

#[test]
fn kkt_matrices_have_the_inertia_of_their_eigenvalues() {
    let mut rng = ChaCha8Rng::seed_from_u64(71);
    // Positive definite H (inertia (nx, m, 0)), indefinite H (more negative
    // eigenvalues: what Ipopt's inertia correction detects), with and
    // without the -delta_c block.
    for (nodes, b, shift, delta) in [
        (10, 4, 1.0, 0.0),
        (10, 4, 1.0, 1e-8),
        (25, 6, 0.5, 0.0),
        (12, 4, -1.5, 0.0),
        (12, 4, -0.7, 1e-6),
        (40, 6, -0.2, 0.0),
    ] {
        let m = banded_kkt(nodes, b, shift, delta, &mut rng);
        let s = Sym::from_dense(&m);
        let out = factorise(&s, 5.0, 5.0);
        assert_eq!(out.iflag, 0, "nodes {nodes}, shift {shift}");
        assert_eq!(
            out.negative as usize,
            eigen_negative(&m),
            "nodes {nodes}, shift {shift}, delta {delta}"
        );
        let r = solve_residual(&s, &out, &mut rng);
        assert!(r < 1e-10, "nodes {nodes}: residual {r:e}");
    }
}

#[test]
fn badly_scaled_matrices_keep_their_inertia() {
    // D K D has the inertia of K for any nonsingular diagonal D (Sylvester);
    // D spans 16 orders of magnitude.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for shift in [1.0, -0.8] {
        let k = banded_kkt(15, 4, shift, 0.0, &mut rng);
        let n = k.nrows();
        let d = DVector::from_fn(n, |_, _| 10f64.powf(rng.random_range(-8.0..8.0)));
        let dk = DMatrix::from_diagonal(&d) * &k * DMatrix::from_diagonal(&d);
        let s = Sym::from_dense(&dk);
        let out = factorise(&s, 5.0, 5.0);
        assert_eq!(out.iflag, 0, "shift {shift}");
        assert_eq!(out.negative as usize, eigen_negative(&k), "shift {shift}");
        // Accuracy measured in the unscaled system: D x solves K (D x) = D^{-1} b.
        let b = DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0));
        let rhs = DMatrix::from_diagonal(&d) * &b;
        let mut x = rhs.as_slice().to_vec();
        let mut w = vec![0.0; n];
        assert!(ma27::solve(n as i32, &out.a, &out.iw, &mut w, &mut x));
        let y = DMatrix::from_diagonal(&d) * DVector::from_vec(x);
        let r = (&k * &y - &b).amax() / (k.amax() * y.amax() + b.amax());
        assert!(r < 1e-8, "shift {shift}: scaled residual {r:e}");
    }
}

#[test]
fn singular_matrices_are_reported_rank_deficient() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    // [[1, 1], [1, 1]]: rank 1.
    let ones = DMatrix::from_element(2, 2, 1.0);
    // The zero matrix of order 4: rank 0.
    let zero = DMatrix::zeros(4, 4);
    // A KKT matrix whose Jacobian repeats a row (linearly dependent
    // constraints, Ipopt's delta_c = 0): rank n - 1.
    let mut kkt = banded_kkt(8, 4, 1.0, 0.0, &mut rng);
    let nx = 8 * 4;
    let (r0, r1) = (nx, nx + 1);
    for j in 0..nx {
        let v = kkt[(r0, j)];
        kkt[(r1, j)] = v;
        kkt[(j, r1)] = v;
    }
    // A diagonal matrix with one exact zero between huge and tiny entries.
    let diag = DMatrix::from_diagonal(&DVector::from_vec(vec![1e10, -1e-10, 0.0, 3.0]));
    for (name, m, rank) in [
        ("ones", ones, 1),
        ("zero", zero, 0),
        ("dependent rows", kkt.clone(), kkt.nrows() - 1),
        ("diagonal", diag, 3),
    ] {
        let s = Sym::from_dense(&m);
        let out = factorise(&s, 5.0, 5.0);
        assert_eq!(out.iflag, 3, "{name}: IFLAG (Ipopt: SYMSOLVER_SINGULAR)");
        assert_eq!(out.ierror as usize, rank, "{name}: rank in INFO(2)");
    }
    // Nonsingular despite entries of 1e-10 and 1e10: not declared singular.
    let s = Sym::from_dense(&DMatrix::from_diagonal(&DVector::from_vec(vec![
        1e10, -1e-10, 1e-300, 3.0,
    ])));
    let out = factorise(&s, 5.0, 5.0);
    assert_eq!((out.iflag, out.negative), (0, 1));
}

#[test]
fn too_small_workspaces_are_reported_with_the_length_needed() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let m = banded_kkt(20, 4, 1.0, 0.0, &mut rng);
    let s = Sym::from_dense(&m);
    // LA = NZ (the values only): IFLAG = -4, INFO(2) the LA needed.
    let out = factorise(&s, 0.0, 5.0);
    assert_eq!(out.iflag, -4);
    let la_needed = out.ierror as usize;
    assert!(la_needed > s.a.len());
    // LIW too small: IFLAG = -3, INFO(2) the LIW needed.
    let out = factorise(&s, 5.0, 0.1);
    assert_eq!(out.iflag, -3);
    assert!(out.ierror > 0);
    // With exactly the lengths returned the factorisation succeeds.
    let (mut icntl, mut cntl) = ([0i32; 30], [0.0; 5]);
    ma27::init(&mut icntl, &mut cntl);
    cntl[0] = 1e-8;
    let n = s.n as i32;
    let nz = s.a.len();
    let mut ikeep = vec![0i32; 3 * s.n];
    let mut info = [0i32; 20];
    ma27::analyse(
        n,
        &s.irn,
        &s.icn,
        (4 * nz + 6 * s.n + 2) as i32,
        &mut ikeep,
        0,
        &mut info,
    );
    let mut a = vec![0.0; la_needed];
    a[..nz].copy_from_slice(&s.a);
    let mut iw = vec![0i32; 1];
    ma27::factorise(
        n, &s.irn, &s.icn, &mut a, &mut iw, &mut ikeep, &cntl, &mut info,
    );
    assert_eq!(info[0], -3);
    let mut iw = vec![0i32; info[1] as usize];
    a[..nz].copy_from_slice(&s.a);
    ma27::factorise(
        n, &s.irn, &s.icn, &mut a, &mut iw, &mut ikeep, &cntl, &mut info,
    );
    assert_eq!(info[0], 0);
    assert_eq!(info[14] as usize, eigen_negative(&m));
}

#[test]
fn analysis_rejects_bad_sizes_and_counts_out_of_range_entries() {
    let mut ikeep = vec![0i32; 6];
    let mut info = [0i32; 20];
    ma27::analyse(0, &[], &[], 10, &mut ikeep, 0, &mut info);
    assert_eq!(info[0], -1);
    // LIW below 2 NZ + 3 N + 1.
    ma27::analyse(2, &[1, 2], &[1, 2], 3, &mut ikeep, 0, &mut info);
    assert_eq!((info[0], info[1]), (-3, 11));
    // An index outside 1..=N: warning IFLAG = 1 with the count in INFO(2).
    ma27::analyse(2, &[1, 3, 2], &[1, 1, 2], 100, &mut ikeep, 0, &mut info);
    assert_eq!((info[0], info[1]), (1, 1));
}

/// `[0, B; B^T, 0]` permuted at random: every diagonal entry is zero, so
/// no 1x1 pivot exists and the factorisation must use 2x2 pivots (INFO(14)
/// > 0); the inertia is `(n/2, n/2, 0)` for a nonsingular `B`.
#[test]
fn zero_diagonals_are_factorised_with_2x2_pivots() {
    let mut rng = ChaCha8Rng::seed_from_u64(27);
    for half in [1, 3, 10, 25] {
        let n = 2 * half;
        let b = DMatrix::from_fn(half, half, |_, _| rng.random_range(-1.0..1.0))
            + DMatrix::identity(half, half) * 2.0;
        let mut m = DMatrix::zeros(n, n);
        m.view_mut((0, half), (half, half)).copy_from(&b);
        m.view_mut((half, 0), (half, half))
            .copy_from(&b.transpose());
        let mut p: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            p.swap(i, rng.random_range(0..=i));
        }
        let pm = DMatrix::from_fn(n, n, |i, j| m[(p[i], p[j])]);
        let s = Sym::from_dense(&pm);
        let out = factorise(&s, 5.0, 5.0);
        assert_eq!(out.iflag, 0, "n = {n}");
        assert_eq!(out.negative as usize, half, "n = {n}");
        assert!(out.two_by_two > 0, "n = {n}: no 2x2 pivot");
        let r = solve_residual(&s, &out, &mut rng);
        assert!(r < 1e-12, "n = {n}: residual {r:e}");
    }
}

/// Ill-conditioned KKT matrices (rows and columns of the primal block
/// scaled by up to 1e-10, as Ipopt's barrier terms scale them near the
/// optimum): the inertia is kept and the backward error is at roundoff
/// level.
#[test]
fn ill_conditioned_kkt_systems_are_solved_to_roundoff() {
    let mut rng = ChaCha8Rng::seed_from_u64(44);
    for decades in [2.0, 6.0, 10.0] {
        let mut k = banded_kkt(12, 4, 1.0, 0.0, &mut rng);
        let nx = 12 * 4;
        for i in 0..nx {
            let scale = 10f64.powf(-decades * rng.random_range(0.0..1.0));
            for j in 0..k.ncols() {
                k[(i, j)] *= scale.sqrt();
                k[(j, i)] *= scale.sqrt();
            }
        }
        let s = Sym::from_dense(&k);
        let out = factorise(&s, 5.0, 5.0);
        assert_eq!(out.iflag, 0);
        assert_eq!(out.negative as usize, eigen_negative(&k), "1e-{decades}");
        let r = solve_residual(&s, &out, &mut rng);
        assert!(r < 1e-12, "1e-{decades}: backward error {r:e}");
    }
}

/// The analysis is kept between factorisations of one pattern (Ipopt's
/// iterations): factorising new values of the same pattern gives the
/// inertia of the new values, not of the first ones.
#[test]
fn refactorising_one_pattern_follows_the_values() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let m = banded_kkt(10, 4, 1.0, 0.0, &mut rng);
    let mut s = Sym::from_dense(&m);
    let first = factorise(&s, 5.0, 5.0);
    assert_eq!(first.negative as usize, eigen_negative(&m));
    // Shift the Hessian block down: more negative eigenvalues, same pattern.
    let nx = 10 * 4;
    let mut shifted = m.clone();
    for i in 0..nx {
        shifted[(i, i)] -= 2.0;
    }
    for (v, (&i, &j)) in s.a.iter_mut().zip(s.irn.iter().zip(&s.icn)) {
        *v = shifted[(i as usize - 1, j as usize - 1)];
    }
    s.dense = shifted.clone();
    let second = factorise(&s, 5.0, 5.0);
    assert_eq!(second.iflag, 0);
    assert_eq!(second.negative as usize, eigen_negative(&shifted));
    assert!(second.negative > first.negative);
    let r = solve_residual(&s, &second, &mut rng);
    assert!(r < 1e-10, "residual {r:e}");
}

/// The factorisation reuses its storage (fronts, contribution blocks,
/// pivots) from call to call on each thread. A sequence of matrices of
/// different orders and kinds (banded KKT, dense indefinite, permuted
/// zero-diagonal with 2x2 pivots and delays, singular, then the first one
/// again) gives, bit for bit, the factor that a thread which has
/// factorised nothing before computes.
#[test]
fn reused_storage_gives_the_factor_of_fresh_storage() {
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    let mut matrices = vec![banded_kkt(30, 6, 0.5, 1e-8, &mut rng)];
    let q = random_orthogonal(12, &mut rng);
    let d = DMatrix::from_diagonal(&DVector::from_fn(12, |i, _| (i as f64 - 5.5) * 0.7));
    matrices.push(&q * d * q.transpose());
    let half = 15;
    let b = DMatrix::from_fn(half, half, |_, _| rng.random_range(-1.0..1.0));
    let mut z = DMatrix::zeros(2 * half, 2 * half);
    z.view_mut((0, half), (half, half)).copy_from(&b);
    z.view_mut((half, 0), (half, half))
        .copy_from(&b.transpose());
    let mut p: Vec<usize> = (0..2 * half).collect();
    for i in (1..2 * half).rev() {
        p.swap(i, rng.random_range(0..=i));
    }
    matrices.push(DMatrix::from_fn(2 * half, 2 * half, |i, j| z[(p[i], p[j])]));
    let mut singular = banded_kkt(8, 4, 1.0, 0.0, &mut rng);
    let last = singular.nrows() - 1;
    let row = singular.row(last - 1).clone_owned();
    singular.row_mut(last).copy_from(&row);
    let col = singular.column(last - 1).clone_owned();
    singular.column_mut(last).copy_from(&col);
    matrices.push(singular);
    matrices.push(matrices[0].clone());
    let reused: Vec<Outcome> = matrices
        .iter()
        .map(|m| factorise(&Sym::from_dense(m), 3.0, 3.0))
        .collect();
    assert!(
        reused[2].two_by_two > 0,
        "the zero-diagonal matrix needs 2x2 pivots"
    );
    assert_eq!(reused[3].iflag, 3, "the singular matrix is reported");
    for (k, (m, r)) in matrices.iter().zip(&reused).enumerate() {
        let s = Sym::from_dense(m);
        let fresh = std::thread::spawn(move || factorise(&s, 3.0, 3.0))
            .join()
            .expect("a fresh thread factorises");
        assert_eq!(
            (r.iflag, r.ierror),
            (fresh.iflag, fresh.ierror),
            "matrix {k}"
        );
        assert_eq!(r.iw, fresh.iw, "matrix {k}: IW");
        let bits = |a: &[f64]| a.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&r.a), bits(&fresh.a), "matrix {k}: A");
    }
}

/// The storage a thread keeps after a factorisation is bounded: within the
/// limit (`KEPT_BYTES`) it is kept, above a limit it is freed, and a
/// factorisation after the freeing gives the same factor to the bit.
#[test]
fn kept_storage_is_freed_above_its_limit() {
    use dmocc_kkt::{factor, ldl, plan};
    std::thread::spawn(|| {
        let mut rng = ChaCha8Rng::seed_from_u64(43);
        let s = Sym::from_dense(&banded_kkt(30, 6, 0.5, 1e-8, &mut rng));
        assert_eq!(factor::kept_bytes(), 0, "a new thread keeps nothing");
        let first = factorise(&s, 3.0, 3.0);
        let kept = factor::kept_bytes();
        assert!(kept > 0 && kept <= factor::KEPT_BYTES, "kept {kept} bytes");
        let p = plan::plan(s.n, &s.irn, &s.icn, None);
        let tests = ldl::PivotTests {
            u: 1e-8,
            absolute: 0.0,
            relative: 64.0 * f64::EPSILON,
        };
        factor::with_storage_kept(kept - 1, |st| {
            factor::factorize_in(&p.triplets, &p.tree, &s.a, tests, st)
        });
        assert_eq!(factor::kept_bytes(), 0, "storage above the limit is freed");
        let again = factorise(&s, 3.0, 3.0);
        assert_eq!(first.iw, again.iw);
        let bits = |a: &[f64]| a.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&first.a), bits(&again.a));
    })
    .join()
    .expect("the thread's assertions hold");
}

#[test]
fn a_solve_on_corrupted_workspace_is_refused() {
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let m = banded_kkt(16, 3, 1.0, 0.0, &mut rng);
    let s = Sym::from_dense(&m);
    let out = factorise(&s, 5.0, 5.0);
    assert_eq!(out.iflag, 0);
    let n = s.n;
    let lnz = out.iw[2] as usize;
    assert!(lnz > 0);
    let solve = |iw: &[i32]| {
        let (mut rhs, mut w) = (vec![1.0; n], vec![0.0; n]);
        ma27::solve(n as i32, &out.a, iw, &mut w, &mut rhs).then_some(rhs)
    };
    let rhs = solve(&out.iw).expect("the stored factor solves");
    assert!(rhs.iter().all(|x| x.is_finite()));
    // An index of L or of the pivot order outside 0..n (negative or n) is
    // refused, wherever it is.
    let li = workspace::HEADER + n + 1;
    let order = li + lnz;
    for at in [li, li + lnz / 2, li + lnz - 1, order, order + n - 1] {
        for bad in [-1, n as i32, i32::MIN] {
            let mut iw = out.iw.clone();
            iw[at] = bad;
            assert!(solve(&iw).is_none(), "IW({at}) = {bad} accepted");
        }
    }
    // So is another order or a missing mark.
    let mut iw = out.iw.clone();
    iw[0] = 0;
    assert!(solve(&iw).is_none());
}
