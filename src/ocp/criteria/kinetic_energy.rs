//! Minimum kinetic energy: J = 1/2 dt sum_{n=0}^{N} pi_n^T (P^T M P)^{-1}(q_n) pi_n, with
//! pi_0 the left and pi_n (n >= 1) the right discrete Legendre transform.
//!
//! With f = 1/2 pi^T Mr^{-1} pi, Mr = P^T M P, w = Mr^{-1} pi, s = P w, Ds = D(P w):
//! - df/dz_a = w^T Pi_a - 1/2 w^T (d_a Mr) w, Pi_a = dpi/dz_a, (d_a Mr) w = D^2F\[M s\]_a + P^T M Ds_a;
//! - d^2 f/dz_a dz_b = V_a^T Mr^{-1} V_b + d^2 (w . pi)/dz_a dz_b|_w - 1/2 w^T (d_a d_b Mr) w
//!   with V_a = Pi_a - (d_a Mr) w and w^T (d_a d_b Mr) w = 2 D^3F\[w\]\[M s\]_ab + 2 Ds_a^T M Ds_b
//!   (the last two only for a, b in u_n).
use super::{Context, CostTerm};
use crate::mechanics::NodalKinematics;
use crate::ocp::iterate::{momentum_term, Iterate};
use crate::ocp::variables::{GradientSink, HessianSink, Var};
use nalgebra::{DMatrix, DVector};

/// Minimum kinetic energy.
#[derive(Clone, Copy, Debug, Default)]
pub struct MinKineticEnergy;

/// Everything of node n's term: local variables, pi, Pi, w and the pieces of d Mr.
struct Local {
    vars: Vec<Var>,
    pi: DVector<f64>,
    /// dpi/dz (d x n_local).
    dpi: DMatrix<f64>,
    w: DVector<f64>,
    mr_inv: DMatrix<f64>,
    /// (d_a Mr) w for the u_n variables (d x d), placed at `own` in vars.
    dmr_w: DMatrix<f64>,
    own: usize,
}

/// diag(m) x, as a row scaling (M is diagonal).
fn scale_rows(m: &DVector<f64>, mut x: DMatrix<f64>) -> DMatrix<f64> {
    for (mut row, &mi) in x.row_iter_mut().zip(m.iter()) {
        row *= mi;
    }
    x
}

fn local(ctx: &Context, it: &Iterate, n: usize) -> Local {
    let term = momentum_term(n, it.dt);
    let at = it.around(n, &term);
    let e = ctx.dynamics.evaluate(&term, &at);
    let d = e.value.len();
    let mut vars = Vec::new();
    let mut cols: Vec<DMatrix<f64>> = Vec::new();
    let mut own = 0;
    for (z, block) in &e.du {
        let m = (n as isize + z) as usize;
        if *z == 0 {
            own = vars.len();
        }
        vars.extend((0..d).map(|i| Var::U(m, i)));
        cols.push(block.clone());
    }
    for &(z, b) in &e.dtau {
        let m = (n as isize + z) as usize;
        vars.extend((0..d).map(|i| Var::Tau(m, i)));
        cols.push(DMatrix::identity(d, d) * b);
    }
    let mut dpi = DMatrix::zeros(d, vars.len());
    for (k, c) in cols.iter().enumerate() {
        dpi.columns_mut(k * d, d).copy_from(c);
    }
    let node: &NodalKinematics = &it.nodes[n];
    let m = &ctx.dynamics.mass;
    let mr = node.jacobian.tr_mul(&scale_rows(m, node.jacobian.clone()));
    let mr_inv = mr
        .clone()
        .cholesky()
        .expect("P^T M P is positive definite")
        .inverse();
    let w = &mr_inv * &e.value;
    let s = &node.jacobian * &w;
    let ds = node.hessian_times(&w);
    let dmr_w =
        node.hessian_contracted(&s.component_mul(m)) + node.jacobian.tr_mul(&scale_rows(m, ds));
    Local {
        vars,
        pi: e.value,
        dpi,
        w,
        mr_inv,
        dmr_w,
        own,
    }
}

/// The nodes' [`Local`] data of an iterate: cached on the iterate (computed once per x
/// for the value, gradient and Hessian), or computed afresh when the cache belongs to
/// another term.
struct Locals(Vec<Local>);

fn locals(ctx: &Context, it: &Iterate) -> std::sync::Arc<Locals> {
    let make = || Locals((0..=it.intervals()).map(|n| local(ctx, it, n)).collect());
    it.criterion_cache(make)
        .unwrap_or_else(|| std::sync::Arc::new(make()))
}

impl CostTerm for MinKineticEnergy {
    /// 1/2 pi^T Mr^{-1} pi: Mr^{-1} couples the branches of one component of the tree.
    fn coupling(&self) -> super::TermCoupling {
        super::TermCoupling::Components
    }
    fn name(&self) -> String {
        "min_kinetic_energy".into()
    }

    fn value(&self, ctx: &Context, it: &Iterate) -> f64 {
        locals(ctx, it)
            .0
            .iter()
            .map(|l| 0.5 * it.dt * l.pi.dot(&l.w))
            .sum()
    }

    fn gradient(&self, ctx: &Context, it: &Iterate, sink: &mut dyn GradientSink) {
        for l in &locals(ctx, it).0 {
            let mut g = l.dpi.tr_mul(&l.w);
            let d = l.w.len();
            let corr = l.dmr_w.tr_mul(&l.w);
            for a in 0..d {
                g[l.own + a] -= 0.5 * corr[a];
            }
            for (var, v) in l.vars.iter().zip(g.iter()) {
                sink.add(*var, it.dt * v);
            }
        }
    }

    fn hessian(&self, ctx: &Context, it: &Iterate, sink: &mut dyn HessianSink) {
        for (n, l) in locals(ctx, it).0.iter().enumerate() {
            let d = l.w.len();
            let mut v = l.dpi.clone();
            for a in 0..d {
                let col = v.column(l.own + a) - l.dmr_w.column(a);
                v.set_column(l.own + a, &col);
            }
            let mut h = v.tr_mul(&(&l.mr_inv * &v));
            // Hessian of w . pi with w held fixed (the momentum term's own curvature).
            let term = momentum_term(n, it.dt);
            let at = it.around(n, &term);
            let offsets: Vec<isize> = term.node_offsets().collect();
            let slot = |z: isize| offsets.iter().position(|&o| o == z).expect("offset") * d;
            for ((z1, z2), block) in ctx.dynamics.hessian(ctx.system, &term, &at, &l.w) {
                let (r, c) = (slot(z1), slot(z2));
                let mut sub = h.view_mut((r, c), (d, d));
                sub += &block;
                if z1 != z2 {
                    let mut sub = h.view_mut((c, r), (d, d));
                    sub += block.transpose();
                }
            }
            // - 1/2 w^T (d_a d_b Mr) w on (u_n, u_n).
            let node = &it.nodes[n];
            let m = &ctx.dynamics.mass;
            let s = &node.jacobian * &l.w;
            let ds = node.hessian_times(&l.w);
            let third = node.third_contracted(ctx.system, &it.u[n], &l.w, &s.component_mul(m));
            let curv = third + ds.tr_mul(&scale_rows(m, ds.clone()));
            let mut sub = h.view_mut((l.own, l.own), (d, d));
            sub -= &curv;
            for a in 0..l.vars.len() {
                for b in 0..=a {
                    sink.add(l.vars[a], l.vars[b], it.dt * h[(a, b)]);
                }
            }
        }
    }
}
