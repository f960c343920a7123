//! One muscle's generalised force Q_m on one interval and its first and second
//! derivatives, by the chain rule through the force's structure instead of one dual
//! (hyper-dual) evaluation of the whole force per variable (pair of variables).
//!
//! At the midpoint, with y = (u_c, du_c, a) over the k crossed coordinates c (2k + 1
//! variables; the other coordinates are constants),
//!
//! Q_j = r_j(u) G(s(y)), s = (x, xdot, a), x = l(u) (the path length less the slack),
//! xdot = -sum_j r_j(u) du_j,
//!
//! and G(x, xdot, a) = F the tendon force ([`MuscleTendonUnit::force`]). So, with
//! Js = ds/dy,
//!
//! dQ_j/dy = G dr_j/dy + r_j Js^T G_s,
//!
//! and for phi = lambda . Q = rho G, rho = sum_j lambda_j r_j(u),
//!
//! d^2 phi = G d^2 rho + d rho g^T + g d rho^T + rho (Js^T G_ss Js + sum_i G_{s_i} d^2 s_i),
//! g = Js^T G_s,
//!
//! where d x = (dl/du, 0, 0), d xdot = (-sum_j du_j dr_j/du, -r_c, 0), d^2 x = d^2 l/du^2 on
//! the u block, d^2 xdot = -sum_j du_j d^2 r_j/du^2 on the u block and -dr_c/du on the
//! (u, du_c) blocks. The path's r, dr, d^2 r, l, dl, d^2 l come from k dual (k (k + 1)/2
//! hyper-dual) evaluations of the path in u alone, and G's derivatives from three dual
//! (six hyper-dual) evaluations of G in s, where the whole force over
//! (u_n, u_{n+1}, a_n, a_{n+1}) took 2k + 2 ((2k + 2)(2k + 3)/2). Finally
//! z = (u_n,c, u_{n+1},c, a_n, a_{n+1}) enters through the linear map y = L z
//! (u = (u_n + u_{n+1})/2, du = (u_{n+1} - u_n)/dt, a = (a_n + a_{n+1})/2):
//! dQ/dz = (dQ/dy) L and d^2 phi/dz^2 = L^T (d^2 phi/dy^2) L.
use super::muscle::MuscleTendonUnit;
use nalgebra::DMatrix;
use num_dual::{Dual64, HyperDual64};

/// The path at u with its derivatives in the crossed coordinates (indices a, b < k).
struct PathJet {
    /// r_j (d).
    r: Vec<f64>,
    /// dr_j/du_a (d x k).
    dr: DMatrix<f64>,
    /// d^2 r_j/du_a du_b, as `d2r[j]` (k x k).
    d2r: Vec<DMatrix<f64>>,
    /// l, dl/du_a, d^2 l/du_a du_b.
    l: f64,
    dl: Vec<f64>,
    d2l: DMatrix<f64>,
}

/// [`PathJet`] of `muscle` at `u` over `crossed`.
fn path_jet(muscle: &MuscleTendonUnit, u: &[f64], crossed: &[usize]) -> PathJet {
    let (d, k) = (u.len(), crossed.len());
    let mut jet = PathJet {
        r: muscle.path.moment_arms(u),
        dr: DMatrix::zeros(d, k),
        d2r: vec![DMatrix::zeros(k, k); d],
        l: muscle.path.length(u),
        dl: vec![0.0; k],
        d2l: DMatrix::zeros(k, k),
    };
    let mut uh: Vec<HyperDual64> = u.iter().map(|&v| HyperDual64::from(v)).collect();
    for a in 0..k {
        for b in a..k {
            uh[crossed[a]].eps1 = 1.0;
            uh[crossed[b]].eps2 = 1.0;
            let r = muscle.path.moment_arms(&uh);
            let l = muscle.path.length(&uh);
            uh[crossed[a]].eps1 = 0.0;
            uh[crossed[b]].eps2 = 0.0;
            for (j, rj) in r.iter().enumerate() {
                jet.dr[(j, a)] = rj.eps1;
                jet.dr[(j, b)] = rj.eps2;
                jet.d2r[j][(a, b)] = rj.eps1eps2;
                jet.d2r[j][(b, a)] = rj.eps1eps2;
            }
            jet.dl[a] = l.eps1;
            jet.dl[b] = l.eps2;
            jet.d2l[(a, b)] = l.eps1eps2;
            jet.d2l[(b, a)] = l.eps1eps2;
        }
    }
    jet
}

/// r_j, dr_j/du_a (d x k), l and dl/du_a of `muscle`'s path at `u`, by k dual evaluations.
fn path_gradient(
    muscle: &MuscleTendonUnit,
    u: &[f64],
    crossed: &[usize],
) -> (Vec<f64>, DMatrix<f64>, f64, Vec<f64>) {
    let (d, k) = (u.len(), crossed.len());
    let (r, l) = (muscle.path.moment_arms(u), muscle.path.length(u));
    let mut dr = DMatrix::zeros(d, k);
    let mut dl = vec![0.0; k];
    let mut ud: Vec<Dual64> = u.iter().map(|&v| Dual64::from(v)).collect();
    for (a, &c) in crossed.iter().enumerate() {
        ud[c].eps = 1.0;
        for (j, rj) in muscle.path.moment_arms(&ud).iter().enumerate() {
            dr[(j, a)] = rj.eps;
        }
        dl[a] = muscle.path.length(&ud).eps;
        ud[c].eps = 0.0;
    }
    (r, dr, l, dl)
}

/// Q (d) and dQ/dy (d x (2k + 1)) at the midpoint u, rate du and activation a.
pub(crate) fn jacobian_at_midpoint(
    muscle: &MuscleTendonUnit,
    crossed: &[usize],
    u: &[f64],
    du: &[f64],
    a: f64,
) -> (Vec<f64>, DMatrix<f64>) {
    let k = crossed.len();
    let (r, dr, l, dl) = path_gradient(muscle, u, crossed);
    let rate = -r.iter().zip(du).map(|(r, v)| r * v).sum::<f64>();
    let s = [l, rate, a];
    let g = muscle.force(s[0], s[1], s[2]);
    let g_s: [f64; 3] = std::array::from_fn(|p| {
        let mut sd = s.map(Dual64::from);
        sd[p].eps = 1.0;
        muscle.force(sd[0], sd[1], sd[2]).eps
    });
    // Js^T G_s: dG/dy.
    let mut dg = vec![0.0; 2 * k + 1];
    for b in 0..k {
        let drate = -(0..du.len()).map(|j| du[j] * dr[(j, b)]).sum::<f64>();
        dg[b] = g_s[0] * dl[b] + g_s[1] * drate;
        dg[k + b] = -g_s[1] * r[crossed[b]];
    }
    dg[2 * k] = g_s[2];
    let jac = DMatrix::from_fn(r.len(), 2 * k + 1, |j, b| {
        let own = if b < k { g * dr[(j, b)] } else { 0.0 };
        own + r[j] * dg[b]
    });
    (r.iter().map(|rj| rj * g).collect(), jac)
}

/// dQ/dy (d x (2k + 1)) as dQ/dz (d x (2k + 2)), z = (u_n, u_{n+1}, a_n, a_{n+1}).
pub(crate) fn to_interval_columns(jac: &DMatrix<f64>, k: usize, dt: f64) -> DMatrix<f64> {
    DMatrix::from_fn(jac.nrows(), 2 * k + 2, |j, alpha| {
        y_of_z(alpha, k, dt)
            .iter()
            .map(|&(p, c)| c * jac[(j, p)])
            .sum()
    })
}

/// G = F(s), dG/ds and d^2 G/ds^2 at s = (x, xdot, a), by six hyper-dual evaluations.
fn force_jet(muscle: &MuscleTendonUnit, s: [f64; 3]) -> (f64, [f64; 3], [[f64; 3]; 3]) {
    let value = muscle.force(s[0], s[1], s[2]);
    let (mut grad, mut hess) = ([0.0; 3], [[0.0; 3]; 3]);
    for p in 0..3 {
        for q in p..3 {
            let mut sh = s.map(HyperDual64::from);
            sh[p].eps1 = 1.0;
            sh[q].eps2 = 1.0;
            let f = muscle.force(sh[0], sh[1], sh[2]);
            grad[p] = f.eps1;
            grad[q] = f.eps2;
            hess[p][q] = f.eps1eps2;
            hess[q][p] = f.eps1eps2;
        }
    }
    (value, grad, hess)
}

/// d^2 (lambda . Q)/dy^2 ((2k + 1) square) at the midpoint u, rate du and activation a.
pub(crate) fn hessian_at_midpoint(
    muscle: &MuscleTendonUnit,
    crossed: &[usize],
    u: &[f64],
    du: &[f64],
    a: f64,
    lambda: &[f64],
) -> DMatrix<f64> {
    let k = crossed.len();
    let n = 2 * k + 1;
    let p = path_jet(muscle, u, crossed);
    let rate = -p.r.iter().zip(du).map(|(r, v)| r * v).sum::<f64>();
    let (g, g_s, g_ss) = force_jet(muscle, [p.l, rate, a]);
    let rho: f64 = p.r.iter().zip(lambda).map(|(r, l)| r * l).sum();
    // Js (3 x n), column by column: ds/dy_b.
    let mut js = vec![[0.0; 3]; n];
    for b in 0..k {
        js[b][0] = p.dl[b];
        js[b][1] = -(0..du.len()).map(|j| du[j] * p.dr[(j, b)]).sum::<f64>();
        js[k + b][1] = -p.r[crossed[b]];
    }
    js[2 * k][2] = 1.0;
    // g = Js^T G_s and d rho (zero beyond the u block).
    let grad_g: Vec<f64> = js
        .iter()
        .map(|c| c[0] * g_s[0] + c[1] * g_s[1] + c[2] * g_s[2])
        .collect();
    let drho: Vec<f64> = (0..n)
        .map(|b| match b < k {
            true => lambda
                .iter()
                .enumerate()
                .map(|(j, l)| l * p.dr[(j, b)])
                .sum(),
            false => 0.0,
        })
        .collect();
    let mut h = DMatrix::zeros(n, n);
    for b in 0..n {
        let gss_jb: [f64; 3] = std::array::from_fn(|q| (0..3).map(|t| g_ss[q][t] * js[b][t]).sum());
        for a in 0..n {
            let quadratic: f64 = (0..3).map(|q| js[a][q] * gss_jb[q]).sum();
            h[(a, b)] = rho * quadratic + drho[a] * grad_g[b] + grad_g[a] * drho[b];
        }
    }
    // The u block: G d^2 rho + rho (G_x d^2 l + G_xdot d^2 xdot), and the (u, du) blocks.
    for a in 0..k {
        for b in 0..k {
            let (mut d2rho, mut d2rate) = (0.0, 0.0);
            for j in 0..lambda.len() {
                d2rho += lambda[j] * p.d2r[j][(a, b)];
                d2rate -= du[j] * p.d2r[j][(a, b)];
            }
            h[(a, b)] += g * d2rho + rho * (g_s[0] * p.d2l[(a, b)] + g_s[1] * d2rate);
        }
        for c in 0..k {
            // d^2 xdot / du_a d(du_c) = -dr_c/du_a.
            let v = -rho * g_s[1] * p.dr[(crossed[c], a)];
            h[(a, k + c)] += v;
            h[(k + c, a)] += v;
        }
    }
    h
}

/// The (y index, coefficient) pairs with dy/dz_alpha != 0 for z_alpha in
/// (u_n (k), u_{n+1} (k), a_n, a_{n+1}): u = (u_n + u_{n+1})/2, du = (u_{n+1} - u_n)/dt,
/// a = (a_n + a_{n+1})/2.
fn y_of_z(alpha: usize, k: usize, dt: f64) -> [(usize, f64); 2] {
    match alpha {
        i if i < k => [(i, 0.5), (k + i, -1.0 / dt)],
        i if i < 2 * k => [(i - k, 0.5), (i, 1.0 / dt)],
        _ => [(2 * k, 0.5), (2 * k, 0.0)],
    }
}

/// L^T H L: the Hessian in y = (u, du, a) at the midpoint ((2k + 1) square) as the Hessian
/// in z = (u_n, u_{n+1}, a_n, a_{n+1}) ((2k + 2) square), L = dy/dz (two entries a column).
pub(crate) fn to_interval_variables(h: &DMatrix<f64>, k: usize, dt: f64) -> DMatrix<f64> {
    let nz = 2 * k + 2;
    DMatrix::from_fn(nz, nz, |alpha, beta| {
        let mut v = 0.0;
        for (p, cp) in y_of_z(alpha, k, dt) {
            for (q, cq) in y_of_z(beta, k, dt) {
                v += cp * cq * h[(p, q)];
            }
        }
        v
    })
}
