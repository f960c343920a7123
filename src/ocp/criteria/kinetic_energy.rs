//! Minimum kinetic energy: J = 1/2 dt sum_{n=0}^{N} pi_n^T (P^T M P)^{-1}(q_n) pi_n, with
//! pi_0 the left and pi_n (n >= 1) the right discrete Legendre transform.
//!
//! With f = 1/2 pi^T Mr^{-1} pi, Mr = P^T M P, w = Mr^{-1} pi, s = P w, Ds = D(P w):
//! - df/dz_a = w^T Pi_a - 1/2 w^T (d_a Mr) w, Pi_a = dpi/dz_a, (d_a Mr) w = D^2F\[M s\]_a + P^T M Ds_a;
//! - d^2 f/dz_a dz_b = V_a^T Mr^{-1} V_b + d^2 (w . pi)/dz_a dz_b|_w - 1/2 w^T (d_a d_b Mr) w
//!   with V_a = Pi_a - (d_a Mr) w and w^T (d_a d_b Mr) w = 2 D^3F\[w\]\[M s\]_ab + 2 Ds_a^T M Ds_b
//!   (the last two only for a, b in u_n).
//!
//! The nodes' terms are computed once per iterate ([`Local`]) into storage of their own;
//! the value, gradient and Hessian then reuse one set of d x d and n_local x n_local work
//! matrices over all nodes.
use super::{Context, CostTerm};
use crate::mechanics::{NodalKinematics, ReducedTerm};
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
    /// M s, s = P w (n).
    ms: DVector<f64>,
    /// Ds = D(P w) (n x d) and M Ds.
    ds: DMatrix<f64>,
    mds: DMatrix<f64>,
    own: usize,
}

/// The term's local variables u_{n+z} (its node offsets z, in order) and tau_{n+z} (its
/// torque offsets), with the position of u_n among them.
fn local_variables(term: &ReducedTerm, n: usize, d: usize) -> (Vec<Var>, usize) {
    let at = |z: isize| (n as isize + z) as usize;
    let mut vars = Vec::with_capacity((term.node_offsets().count() + term.torque.len()) * d);
    let mut own = 0;
    for z in term.node_offsets() {
        if z == 0 {
            own = vars.len();
        }
        vars.extend((0..d).map(|i| Var::U(at(z), i)));
    }
    for &(z, _) in &term.torque {
        vars.extend((0..d).map(|i| Var::Tau(at(z), i)));
    }
    (vars, own)
}

/// `x` copied into `out`, in out's storage when the shapes agree.
fn copy_into(x: &DMatrix<f64>, out: &mut DMatrix<f64>) {
    if out.shape() == x.shape() {
        out.copy_from(x);
    } else {
        *out = x.clone();
    }
}

/// diag(m) x written into `out` (resized to x's shape).
fn scale_rows_into(m: &DVector<f64>, x: &DMatrix<f64>, out: &mut DMatrix<f64>) {
    copy_into(x, out);
    for (mut row, &mi) in out.row_iter_mut().zip(m.iter()) {
        row *= mi;
    }
}

/// Storage of [`local`] reused over the nodes: de/du_{n+z} and M P.
struct LocalScratch {
    blocks: [DMatrix<f64>; 3],
    mp: DMatrix<f64>,
}

/// Node n's [`Local`].
fn local(ctx: &Context, it: &Iterate, n: usize, scratch: &mut LocalScratch) -> Local {
    let term = momentum_term(n, it.dt);
    let at = it.around(n, &term);
    let node: &NodalKinematics = &it.nodes[n];
    let d = node.dofs();
    let m = &ctx.dynamics.mass;
    let mut pi = DVector::zeros(d);
    ctx.dynamics.value_into(&term, &at, pi.as_mut_slice());
    ctx.dynamics.du_blocks_into(&term, &at, &mut scratch.blocks);
    let (vars, own) = local_variables(&term, n, d);
    let mut dpi = DMatrix::zeros(d, vars.len());
    for (k, z) in term.node_offsets().enumerate() {
        dpi.columns_mut(k * d, d)
            .copy_from(&scratch.blocks[(z + 1) as usize]);
    }
    let first_tau = term.node_offsets().count() * d;
    for (k, &(_, b)) in term.torque.iter().enumerate() {
        for i in 0..d {
            dpi[(i, first_tau + k * d + i)] = b;
        }
    }
    // Mr by the dense product: the tree's P_a^T M P_b (parallel-axis sums about each
    // joint) cancels digits that Mr^{-1} then amplifies, and the objective's central
    // differences show it (tests/ocp_derivatives.rs).
    scale_rows_into(m, &node.jacobian, &mut scratch.mp);
    let mr_inv = node
        .jacobian
        .tr_mul(&scratch.mp)
        .cholesky()
        .expect("P^T M P is positive definite")
        .inverse();
    let w = &mr_inv * &pi;
    let ms = (&node.jacobian * &w).component_mul(m);
    let ds = node.hessian_times(&w);
    let mut mds = DMatrix::zeros(0, 0);
    scale_rows_into(m, &ds, &mut mds);
    let mut dmr_w = node.hessian_contracted(&ms);
    dmr_w.gemm_tr(1.0, &node.jacobian, &mds, 1.0);
    Local {
        vars,
        pi,
        dpi,
        w,
        mr_inv,
        dmr_w,
        ms,
        ds,
        mds,
        own,
    }
}

/// The nodes' [`Local`] data of an iterate: cached on the iterate (computed once per x
/// for the value, gradient and Hessian), or computed afresh when the cache belongs to
/// another term.
struct Locals(Vec<Local>);

fn locals(ctx: &Context, it: &Iterate) -> std::sync::Arc<Locals> {
    let make = || {
        let mut scratch = LocalScratch {
            blocks: std::array::from_fn(|_| DMatrix::zeros(0, 0)),
            mp: DMatrix::zeros(0, 0),
        };
        Locals(
            (0..=it.intervals())
                .map(|n| local(ctx, it, n, &mut scratch))
                .collect(),
        )
    };
    it.criterion_cache(make)
        .unwrap_or_else(|| std::sync::Arc::new(make()))
}

/// The work matrices of [`MinKineticEnergy::hessian`], reused over the nodes.
#[derive(Default)]
struct HessianWork {
    /// V = Pi - (d Mr) w on u_n's columns (d x n_local), Mr^{-1} V, and h (n_local^2).
    v: DMatrix<f64>,
    mr_inv_v: DMatrix<f64>,
    h: DMatrix<f64>,
    /// The blocks of d^2 (w . pi) (see `ReducedDynamics::hessian_into`).
    momentum: Vec<((isize, isize), DMatrix<f64>)>,
    /// w^T (d_a d_b Mr) w / 2 on (u_n, u_n).
    curvature: DMatrix<f64>,
}

impl HessianWork {
    /// Node n's local Hessian d^2 f / dz dz (n_local x n_local) into `self.h`.
    fn node(&mut self, ctx: &Context, it: &Iterate, n: usize, l: &Local) {
        let d = l.w.len();
        let nv = l.vars.len();
        copy_into(&l.dpi, &mut self.v);
        for a in 0..d {
            for i in 0..d {
                self.v[(i, l.own + a)] -= l.dmr_w[(i, a)];
            }
        }
        if self.mr_inv_v.shape() != (d, nv) {
            self.mr_inv_v = DMatrix::zeros(d, nv);
            self.h = DMatrix::zeros(nv, nv);
        }
        self.mr_inv_v.gemm(1.0, &l.mr_inv, &self.v, 0.0);
        self.h.gemm_tr(1.0, &self.v, &self.mr_inv_v, 0.0);
        // Hessian of w . pi with w held fixed (the momentum term's own curvature).
        let term = momentum_term(n, it.dt);
        let at = it.around(n, &term);
        let slot = |z: isize| {
            term.node_offsets()
                .position(|o| o == z)
                .expect("a block of the term's own offsets")
                * d
        };
        let k = ctx
            .dynamics
            .hessian_into(ctx.system, &term, &at, &l.w, &mut self.momentum);
        for ((z1, z2), block) in &self.momentum[..k] {
            let (r, c) = (slot(*z1), slot(*z2));
            let mut sub = self.h.view_mut((r, c), (d, d));
            sub += block;
            if z1 != z2 {
                let mut sub = self.h.view_mut((c, r), (d, d));
                sub += block.transpose();
            }
        }
        // - 1/2 w^T (d_a d_b Mr) w on (u_n, u_n).
        it.nodes[n].third_contracted_into(ctx.system, &it.u[n], &l.w, &l.ms, &mut self.curvature);
        self.curvature.gemm_tr(1.0, &l.ds, &l.mds, 1.0);
        let mut sub = self.h.view_mut((l.own, l.own), (d, d));
        sub -= &self.curvature;
    }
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
            let d = l.w.len();
            for (k, var) in l.vars.iter().enumerate() {
                let mut g = l.dpi.column(k).dot(&l.w);
                if (l.own..l.own + d).contains(&k) {
                    g -= 0.5 * l.dmr_w.column(k - l.own).dot(&l.w);
                }
                sink.add(*var, it.dt * g);
            }
        }
    }

    fn hessian(&self, ctx: &Context, it: &Iterate, sink: &mut dyn HessianSink) {
        let mut work = HessianWork::default();
        for (n, l) in locals(ctx, it).0.iter().enumerate() {
            work.node(ctx, it, n, l);
            for a in 0..l.vars.len() {
                for b in 0..=a {
                    sink.add(l.vars[a], l.vars[b], it.dt * work.h[(a, b)]);
                }
            }
        }
    }
}
