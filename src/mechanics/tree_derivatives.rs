//! Derivatives of q = F(u) for trees of revolute, universal and fixed joints from the
//! world joint axes, in time and memory linear in the number of non-zeros of DF.
//!
//! Every degree of freedom j of such a tree turns the bodies of its subtree about a world
//! axis omega_j through a world point p_j. With r the position phi_k - p_j of a body's
//! centre of mass or one of its directors d_I, and the dofs of a multi-index sorted from
//! the base outwards (a_1 upstream of a_2 ... upstream of a_m, all on the path to body k):
//!
//!   dF_k/du_j = omega_j x r_j,   D^alpha F_k = omega_{a_1} x (omega_{a_2} x ... (omega_{a_m} x r_{a_m})),
//!
//! because d omega_j/du_i = omega_i x omega_j, d p_j/du_i = omega_i x (p_j - p_i) and
//! d r/du_i = omega_i x r for i upstream of j, and a x (.) is a derivation of the cross
//! product (Jacobi's identity); derivatives in dofs on different branches vanish. Every
//! contraction the transcription needs (D^2F\[y\], D(DF mu), D^3F\[mu\]\[y\],
//! P_a^T M P_b and D(P_a mu)^T M P_b) then reduces to sums over subtrees of 3 x 3 outer
//! products, accumulated from the leaves to the base: O(1) work per pair of dofs on a
//! common path instead of O(n) per pair, and no n x d^2 array.
use super::body::BODY_COORDINATES;
use super::joint::JointKind;
use super::kinematics::{axis_rotation, body_vector, cross_matrix};
use super::system::MultibodySystem;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// The tree of degrees of freedom: which dof is the next one towards the base.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct DofTree {
    /// For each dof, the next dof on its path to the base (None at the base).
    pub parent: Vec<Option<usize>>,
    /// All dofs, each after its parent.
    pub order: Vec<usize>,
    /// For each body, the last dof on its path from the base (None when welded to it).
    pub body_dof: Vec<Option<usize>>,
}

impl DofTree {
    /// The dof tree of `system`, or None when a joint is spherical or free (those take the
    /// hyper-dual path of `mechanics::nodal`).
    pub(crate) fn new(system: &MultibodySystem) -> Option<Self> {
        let d = system.dofs();
        let mut parent = vec![None; d];
        let mut order = Vec::with_capacity(d);
        let mut body_dof = vec![None; system.bodies().len()];
        for &j in system.topological_order() {
            let joint = &system.joints()[j];
            let off = system.dof_offset(j);
            let upstream = joint.parent.and_then(|p| body_dof[p]);
            let last = match joint.kind {
                JointKind::Revolute { .. } => {
                    parent[off] = upstream;
                    order.push(off);
                    Some(off)
                }
                JointKind::Universal { .. } => {
                    parent[off] = upstream;
                    parent[off + 1] = Some(off);
                    order.extend([off, off + 1]);
                    Some(off + 1)
                }
                JointKind::Fixed => upstream,
                JointKind::Spherical | JointKind::Free => return None,
            };
            body_dof[joint.child] = last;
        }
        Some(DofTree {
            parent,
            order,
            body_dof,
        })
    }

    /// The dofs on the path from `j` to the base, `j` first.
    pub(crate) fn path(&self, j: Option<usize>) -> impl Iterator<Item = usize> + '_ {
        std::iter::successors(j, move |&i| self.parent[i])
    }
}

/// World axes omega_j and points p_j of all dofs at one configuration.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct TreeAxes {
    /// omega_j (unit).
    pub omega: Vec<Vector3<f64>>,
    /// p_j, a point on the axis (the joint point).
    pub point: Vec<Vector3<f64>>,
    /// Each body's rotation R_k (kept as storage for the next configuration).
    rotation: Vec<Matrix3<f64>>,
    /// Each body's origin o_k, the image of its joint's child point.
    origin: Vec<Vector3<f64>>,
}

/// The position vectors r of body k's coordinates for dof j: phi_k - p_j, d_1, d_2, d_3.
#[inline]
fn body_vectors(q: &[f64], k: usize, p: &Vector3<f64>) -> [Vector3<f64>; 4] {
    [
        body_vector(q, k, 0) - p,
        body_vector(q, k, 1),
        body_vector(q, k, 2),
        body_vector(q, k, 3),
    ]
}

/// Writes the three components of `v` into `out[o..o + 3]`.
#[inline]
fn put(out: &mut [f64], o: usize, v: &Vector3<f64>) {
    out[o..o + 3].copy_from_slice(v.as_slice());
}

/// The three coordinates of the cross-product part of a 3 x 3 outer-product sum
/// O = sum a b^T: sum a x b.
#[inline]
fn axial(o: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        o[(1, 2)] - o[(2, 1)],
        o[(2, 0)] - o[(0, 2)],
        o[(0, 1)] - o[(1, 0)],
    )
}

/// The subtree sums C_j of [`TreeAxes::outer_sums_into`] and the y_phi sums they need.
#[derive(Default)]
struct OuterSums {
    c: Vec<Matrix3<f64>>,
    yphi: Vec<Vector3<f64>>,
}

/// Storage of [`TreeAxes::third_contracted_into`].
#[derive(Default)]
struct ThirdScratch {
    outer: OuterSums,
    b: Vec<Matrix3<f64>>,
    e: Vec<Matrix3<f64>>,
    uu: Vec<Vector3<f64>>,
    vv: Vec<Vector3<f64>>,
}

/// Storage of [`TreeAxes::hessian_times_mass_product_into`].
#[derive(Default)]
struct MixedScratch {
    sums: PairSums,
    uu: Vec<Vector3<f64>>,
    vv: Vec<Vector3<f64>>,
    h: Vec<Matrix3<f64>>,
    gsum: Vec<Vector3<f64>>,
}

thread_local! {
    /// Storage of the allocation-free contractions, one per thread.
    static THIRD_SCRATCH: std::cell::RefCell<ThirdScratch> = std::cell::RefCell::default();
    static MIXED_SCRATCH: std::cell::RefCell<MixedScratch> = std::cell::RefCell::default();
    static OUTER_SCRATCH: std::cell::RefCell<OuterSums> = std::cell::RefCell::default();
    static PAIR_SCRATCH: std::cell::RefCell<PairSums> = std::cell::RefCell::default();
}

/// The mass-weighted subtree sums of a pair of configurations (a, b) that
/// P_a^T M P_b and its derivative need, per dof s:
/// G_s = sum_k (m_k phi_k phi'_k^T + sum_I E_I d_Ik d'_Ik^T), c_s = sum m_k phi_k,
/// c'_s = sum m_k phi'_k, mu_s = sum m_k (k over the bodies moved by s).
#[derive(Default)]
struct PairSums {
    g: Vec<Matrix3<f64>>,
    c: Vec<Vector3<f64>>,
    c2: Vec<Vector3<f64>>,
    m: Vec<f64>,
}

impl TreeAxes {
    /// q = F(u) (written into `q`), the axes, and the Jacobian DF(u) (written into
    /// `jacobian`, n x d, zeroed here).
    pub(crate) fn evaluate(
        system: &MultibodySystem,
        tree: &DofTree,
        u: &[f64],
        q: &mut [f64],
        jacobian: &mut DMatrix<f64>,
    ) -> Self {
        let mut axes = TreeAxes::empty();
        axes.evaluate_into(system, tree, u, q, jacobian);
        axes
    }

    /// No axes yet (filled by [`TreeAxes::configuration_into`]).
    fn empty() -> Self {
        TreeAxes {
            omega: Vec::new(),
            point: Vec::new(),
            rotation: Vec::new(),
            origin: Vec::new(),
        }
    }

    /// [`TreeAxes::evaluate`] into these axes, reusing their storage: no allocation after
    /// the first call for a system.
    pub(crate) fn evaluate_into(
        &mut self,
        system: &MultibodySystem,
        tree: &DofTree,
        u: &[f64],
        q: &mut [f64],
        jacobian: &mut DMatrix<f64>,
    ) {
        self.configuration_into(system, u, q);
        jacobian.as_mut_slice().fill(0.0);
        for k in 0..system.bodies().len() {
            for j in tree.path(tree.body_dof[k]) {
                let w = self.omega[j];
                let r = body_vectors(q, k, &self.point[j]);
                let mut col = jacobian.column_mut(j);
                let col = col.as_mut_slice();
                for (i, ri) in r.iter().enumerate() {
                    put(col, BODY_COORDINATES * k + 3 * i, &w.cross(ri));
                }
            }
        }
    }

    /// q = F(u) and the axes only.
    pub(crate) fn configuration(system: &MultibodySystem, u: &[f64], q: &mut [f64]) -> Self {
        let mut axes = TreeAxes::empty();
        axes.configuration_into(system, u, q);
        axes
    }

    /// q = F(u) (into `q`) and the axes (into these, reusing their storage): the bodies'
    /// rotations R_k and origins o_k from the base outwards, omega_j = R_parent a_j and
    /// p_j = o_parent + R_parent x_j.
    fn configuration_into(&mut self, system: &MultibodySystem, u: &[f64], q: &mut [f64]) {
        let d = system.dofs();
        let nb = system.bodies().len();
        let TreeAxes {
            omega,
            point,
            rotation: rot,
            origin,
        } = self;
        omega.clear();
        omega.resize(d, Vector3::zeros());
        point.clear();
        point.resize(d, Vector3::zeros());
        rot.clear();
        rot.resize(nb, Matrix3::identity());
        origin.clear();
        origin.resize(nb, Vector3::zeros());
        for &j in system.topological_order() {
            let joint = &system.joints()[j];
            let off = system.dof_offset(j);
            let (r_p, o_p) = match joint.parent {
                None => (Matrix3::identity(), Vector3::zeros()),
                Some(p) => (rot[p], origin[p]),
            };
            let x_j = o_p + r_p * joint.parent_point;
            let r_rel = match &joint.kind {
                JointKind::Revolute { axis } => {
                    omega[off] = r_p * axis;
                    point[off] = x_j;
                    axis_rotation(axis, u[off])
                }
                JointKind::Universal { first, second } => {
                    let r1 = axis_rotation(first, u[off]);
                    omega[off] = r_p * first;
                    omega[off + 1] = r_p * (r1 * second);
                    point[off] = x_j;
                    point[off + 1] = x_j;
                    r1 * axis_rotation(second, u[off + 1])
                }
                JointKind::Fixed => Matrix3::identity(),
                JointKind::Spherical | JointKind::Free => {
                    unreachable!("DofTree::new refuses spherical and free joints")
                }
            };
            let r_k = r_p * r_rel;
            origin[joint.child] = x_j - r_k * joint.child_point;
            rot[joint.child] = r_k;
        }
        for (k, body) in system.bodies().iter().enumerate() {
            let o = BODY_COORDINATES * k;
            put(q, o, &(origin[k] + rot[k] * body.centre_of_mass));
            for col in 0..3 {
                put(
                    q,
                    o + 3 + 3 * col,
                    &(rot[k] * body.principal_axes.column(col)),
                );
            }
        }
    }

    /// Sums over the bodies moved by each dof of `per_body(k)`, accumulated leaves first,
    /// into `acc` (reusing its storage).
    fn subtree_sums_into<T>(
        tree: &DofTree,
        zero: T,
        mut per_body: impl FnMut(usize) -> T,
        acc: &mut Vec<T>,
    ) where
        T: Copy + std::ops::AddAssign,
    {
        acc.clear();
        acc.resize(tree.parent.len(), zero);
        for (k, dof) in tree.body_dof.iter().enumerate() {
            if let Some(j) = *dof {
                acc[j] += per_body(k);
            }
        }
        for &j in tree.order.iter().rev() {
            if let Some(p) = tree.parent[j] {
                let v = acc[j];
                acc[p] += v;
            }
        }
    }

    /// Prefix sums along the paths from the base: out_j = f(j) + out_{parent(j)}, into
    /// `out`, reusing its storage.
    fn path_sums_into<T>(tree: &DofTree, zero: T, f: impl Fn(usize) -> T, out: &mut Vec<T>)
    where
        T: Copy + std::ops::Add<Output = T>,
    {
        out.clear();
        out.resize(tree.parent.len(), zero);
        for &j in &tree.order {
            out[j] = f(j) + tree.parent[j].map_or(zero, |p| out[p]);
        }
    }

    /// C_j = sum over bodies moved by j of sum_r r y_r^T (r = phi - p_j, d_1, d_2, d_3 and
    /// y_r the matching slices of y), into `out.c` (reusing the storage of `out`).
    fn outer_sums_into(&self, tree: &DofTree, q: &[f64], y: &[f64], out: &mut OuterSums) {
        let OuterSums { c, yphi } = out;
        Self::subtree_sums_into(
            tree,
            Matrix3::zeros(),
            |k| {
                let mut m = Matrix3::zeros();
                for i in 0..4 {
                    m += body_vector(q, k, i) * body_vector(y, k, i).transpose();
                }
                m
            },
            c,
        );
        Self::subtree_sums_into(tree, Vector3::zeros(), |k| body_vector(y, k, 0), yphi);
        for (j, cj) in c.iter_mut().enumerate() {
            *cj -= self.point[j] * yphi[j].transpose();
        }
    }

    /// D^2F\[y\] (d x d): entry (i, j) = y . d^2F/du_i du_j = omega_i . (C_j omega_j -
    /// omega_j tr C_j) for i upstream of or equal to j, symmetric, zero off common paths.
    pub(crate) fn hessian_contracted(&self, tree: &DofTree, q: &[f64], y: &[f64]) -> DMatrix<f64> {
        let d = tree.parent.len();
        let mut out = DMatrix::zeros(d, d);
        self.hessian_contracted_into(tree, q, y, &mut out);
        out
    }

    /// [`TreeAxes::hessian_contracted`] into `out` (d x d, overwritten), allocation-free
    /// after the first call on a thread.
    pub(crate) fn hessian_contracted_into(
        &self,
        tree: &DofTree,
        q: &[f64],
        y: &[f64],
        out: &mut DMatrix<f64>,
    ) {
        let d = tree.parent.len();
        zeroed(out, d);
        OUTER_SCRATCH.with_borrow_mut(|sums| {
            self.outer_sums_into(tree, q, y, sums);
            for j in 0..d {
                let w = sums.c[j] * self.omega[j] - self.omega[j] * sums.c[j].trace();
                for i in tree.path(Some(j)) {
                    let v = self.omega[i].dot(&w);
                    out[(i, j)] = v;
                    out[(j, i)] = v;
                }
            }
        });
    }

    /// D(DF mu) (n x d): column a, body k (a on its path, L its last dof):
    /// U_a x (omega_a x r_a) + omega_a x ((U_L - U_a) x x_k - (V_L - V_a)) with
    /// U_j = sum_{i up to j} mu_i omega_i, V_j = sum mu_i omega_i x p_i (V only for phi).
    pub(crate) fn hessian_times(&self, tree: &DofTree, q: &[f64], mu: &[f64]) -> DMatrix<f64> {
        let d = tree.parent.len();
        let (uu, vv) = self.prefix(tree, mu);
        let mut out = DMatrix::zeros(q.len(), d);
        for k in 0..tree.body_dof.len() {
            let Some(last) = tree.body_dof[k] else {
                continue;
            };
            let x = [
                body_vector(q, k, 0),
                body_vector(q, k, 1),
                body_vector(q, k, 2),
                body_vector(q, k, 3),
            ];
            for a in tree.path(Some(last)) {
                let w = self.omega[a];
                let du = uu[last] - uu[a];
                let mut col = out.column_mut(a);
                let col = col.as_mut_slice();
                for (i, xi) in x.iter().enumerate() {
                    let r = if i == 0 { xi - self.point[a] } else { *xi };
                    let mut inner = du.cross(xi);
                    if i == 0 {
                        inner -= vv[last] - vv[a];
                    }
                    let v = uu[a].cross(&w.cross(&r)) + w.cross(&inner);
                    put(col, BODY_COORDINATES * k + 3 * i, &v);
                }
            }
        }
        out
    }

    /// U_j and V_j of [`TreeAxes::hessian_times`].
    fn prefix(&self, tree: &DofTree, mu: &[f64]) -> (Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
        let (mut uu, mut vv) = (Vec::new(), Vec::new());
        self.prefix_into(tree, mu, &mut uu, &mut vv);
        (uu, vv)
    }

    /// [`TreeAxes::prefix`] into `uu` and `vv`, reusing their storage.
    fn prefix_into(
        &self,
        tree: &DofTree,
        mu: &[f64],
        uu: &mut Vec<Vector3<f64>>,
        vv: &mut Vec<Vector3<f64>>,
    ) {
        Self::path_sums_into(tree, Vector3::zeros(), |j| self.omega[j] * mu[j], uu);
        Self::path_sums_into(
            tree,
            Vector3::zeros(),
            |j| (self.omega[j] * mu[j]).cross(&self.point[j]),
            vv,
        );
    }

    /// D^3F\[mu\]\[y\] (d x d): entry (j, k), j upstream of or equal to k, is
    /// U_j . (B_k omega_j - beta_k omega_j) + omega_j . (B_k (U_k - U_j) - beta_k (U_k - U_j)) +
    /// omega_j . (D_k omega_k - delta_k omega_k), with B_k = \[omega_k\]x C_k,
    /// beta_k = tr B_k, D_k = sum over dofs i strictly below k of mu_i B_i,
    /// delta_k = tr D_k (the dof i of the sum upstream of j, between j and k, or below k).
    pub(crate) fn third_contracted(
        &self,
        tree: &DofTree,
        q: &[f64],
        mu: &[f64],
        y: &[f64],
    ) -> DMatrix<f64> {
        let d = tree.parent.len();
        let mut out = DMatrix::zeros(d, d);
        self.third_contracted_into(tree, q, mu, y, &mut out);
        out
    }

    /// [`TreeAxes::third_contracted`] into `out` (d x d, overwritten), allocation-free
    /// after the first call on a thread.
    pub(crate) fn third_contracted_into(
        &self,
        tree: &DofTree,
        q: &[f64],
        mu: &[f64],
        y: &[f64],
        out: &mut DMatrix<f64>,
    ) {
        let d = tree.parent.len();
        zeroed(out, d);
        THIRD_SCRATCH.with_borrow_mut(|scratch| {
            let ThirdScratch {
                outer,
                b,
                e,
                uu,
                vv,
            } = scratch;
            self.outer_sums_into(tree, q, y, outer);
            let c = &outer.c;
            b.clear();
            b.extend((0..d).map(|k| cross_matrix(&self.omega[k]) * c[k]));
            // E_k = sum over dofs i at or below k of mu_i B_i; D_k = E_k - mu_k B_k.
            e.clear();
            e.extend((0..d).map(|k| b[k] * mu[k]));
            for &j in tree.order.iter().rev() {
                if let Some(p) = tree.parent[j] {
                    let v = e[j];
                    e[p] += v;
                }
            }
            self.prefix_into(tree, mu, uu, vv);
            for k in 0..d {
                let wk = self.omega[k];
                let beta = b[k].trace();
                let dk = e[k] - b[k] * mu[k];
                let below = dk * wk - wk * dk.trace();
                for j in tree.path(Some(k)) {
                    let wj = self.omega[j];
                    let du = uu[k] - uu[j];
                    let v = uu[j].dot(&(b[k] * wj - wj * beta))
                        + wj.dot(&(b[k] * du - du * beta))
                        + wj.dot(&below);
                    out[(j, k)] = v;
                    out[(k, j)] = v;
                }
            }
        });
    }

    fn pair_sums(tree: &DofTree, mass: &[f64], qa: &[f64], qb: &[f64]) -> PairSums {
        let mut sums = PairSums::default();
        Self::pair_sums_into(tree, mass, qa, qb, &mut sums);
        sums
    }

    /// [`TreeAxes::pair_sums`] into `sums`, reusing its storage.
    fn pair_sums_into(tree: &DofTree, mass: &[f64], qa: &[f64], qb: &[f64], sums: &mut PairSums) {
        let PairSums { g, c, c2, m } = sums;
        Self::subtree_sums_into(
            tree,
            Matrix3::zeros(),
            |k| {
                let mut m = Matrix3::zeros();
                for i in 0..4 {
                    let w = mass[BODY_COORDINATES * k + 3 * i];
                    m += body_vector(qa, k, i) * (body_vector(qb, k, i) * w).transpose();
                }
                m
            },
            g,
        );
        Self::subtree_sums_into(
            tree,
            Vector3::zeros(),
            |k| body_vector(qa, k, 0) * mass[BODY_COORDINATES * k],
            c,
        );
        Self::subtree_sums_into(
            tree,
            Vector3::zeros(),
            |k| body_vector(qb, k, 0) * mass[BODY_COORDINATES * k],
            c2,
        );
        Self::subtree_sums_into(tree, 0.0, |k| mass[BODY_COORDINATES * k], m);
    }

    /// O = sum over bodies moved by s of (weighted) a b^T, a = phi - p_i (node a) or d_I,
    /// b = phi' - p'_j (node b) or d'_I.
    #[inline]
    fn pair_outer(
        sums: &PairSums,
        s: usize,
        p_i: &Vector3<f64>,
        p_j: &Vector3<f64>,
    ) -> Matrix3<f64> {
        sums.g[s] - p_i * sums.c2[s].transpose() - sums.c[s] * p_j.transpose()
            + p_i * p_j.transpose() * sums.m[s]
    }

    /// P_a^T M P_b (d x d) for this configuration (a) and `other` (b): entry (i, j) =
    /// tr(O) omega_i . omega'_j - omega'_j . (O omega_i), O = [`TreeAxes::pair_outer`]
    /// over the deeper of i and j, zero off common paths.
    pub(crate) fn mass_product(
        &self,
        other: &TreeAxes,
        tree: &DofTree,
        mass: &[f64],
        qa: &[f64],
        qb: &[f64],
    ) -> DMatrix<f64> {
        let d = tree.parent.len();
        let mut out = DMatrix::zeros(d, d);
        let sums = Self::pair_sums(tree, mass, qa, qb);
        self.mass_product_entries(other, tree, &sums, |r, c, v| out[(r, c)] = v);
        out
    }

    /// out += alpha P_a^T M P_b on the common-path entries (the others are zero),
    /// allocation-free after the first call on a thread.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn mass_product_add(
        &self,
        other: &TreeAxes,
        tree: &DofTree,
        mass: &[f64],
        qa: &[f64],
        qb: &[f64],
        alpha: f64,
        out: &mut DMatrix<f64>,
    ) {
        PAIR_SCRATCH.with_borrow_mut(|sums| {
            Self::pair_sums_into(tree, mass, qa, qb, sums);
            self.mass_product_entries(other, tree, sums, |r, c, v| out[(r, c)] += v * alpha);
        });
    }

    /// Hands every common-path entry (r, c, value) of P_a^T M P_b to `put`.
    fn mass_product_entries(
        &self,
        other: &TreeAxes,
        tree: &DofTree,
        sums: &PairSums,
        mut put: impl FnMut(usize, usize, f64),
    ) {
        for s in 0..tree.parent.len() {
            for i in tree.path(Some(s)) {
                for (r, c) in [(i, s), (s, i)] {
                    let o = Self::pair_outer(sums, s, &self.point[r], &other.point[c]);
                    let (wr, wc) = (self.omega[r], other.omega[c]);
                    put(r, c, o.trace() * wr.dot(&wc) - wc.dot(&(o * wr)));
                    if i == s {
                        break;
                    }
                }
            }
        }
    }

    /// D(P_a mu)^T M P_b (d x d): entry (a, b) = T1 + T2 with, O as in
    /// [`TreeAxes::mass_product`] for (a, b) and s the deeper of a and b,
    /// T1 = (U_a . omega'_b) omega_a . axial(O) - (omega'_b x omega_a) . (O U_a),
    /// T2 = tr(R) omega_a . omega'_b - omega'_b . (R omega_a),
    /// R = H_s - g_s p'_b^T - \[U_a\]x (G_s - c_s p'_b^T) + V_a (c'_s - m_s p'_b)^T,
    /// H_s = sum m_k (U_L x phi_k - V_L) phi'_k^T + sum_I E_I (U_L x d_Ik) d'_Ik^T,
    /// g_s = sum m_k (U_L x phi_k - V_L) (L the body's last dof).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn hessian_times_mass_product(
        &self,
        other: &TreeAxes,
        tree: &DofTree,
        mass: &[f64],
        qa: &[f64],
        qb: &[f64],
        mu: &[f64],
    ) -> DMatrix<f64> {
        let d = tree.parent.len();
        let mut out = DMatrix::zeros(d, d);
        self.hessian_times_mass_product_into(other, tree, mass, qa, qb, mu, &mut out);
        out
    }

    /// [`TreeAxes::hessian_times_mass_product`] into `out` (d x d, overwritten),
    /// allocation-free after the first call on a thread.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn hessian_times_mass_product_into(
        &self,
        other: &TreeAxes,
        tree: &DofTree,
        mass: &[f64],
        qa: &[f64],
        qb: &[f64],
        mu: &[f64],
        out: &mut DMatrix<f64>,
    ) {
        let d = tree.parent.len();
        zeroed(out, d);
        MIXED_SCRATCH.with_borrow_mut(|scratch| {
            let MixedScratch {
                sums,
                uu,
                vv,
                h,
                gsum,
            } = scratch;
            Self::pair_sums_into(tree, mass, qa, qb, sums);
            self.prefix_into(tree, mu, uu, vv);
            Self::subtree_sums_into(
                tree,
                Matrix3::zeros(),
                |k| {
                    let last = tree.body_dof[k].expect("bodies with dofs only");
                    let mut m = Matrix3::zeros();
                    for i in 0..4 {
                        let w = mass[BODY_COORDINATES * k + 3 * i];
                        let mut x = uu[last].cross(&body_vector(qa, k, i));
                        if i == 0 {
                            x -= vv[last];
                        }
                        m += x * (body_vector(qb, k, i) * w).transpose();
                    }
                    m
                },
                h,
            );
            Self::subtree_sums_into(
                tree,
                Vector3::zeros(),
                |k| {
                    let last = tree.body_dof[k].expect("bodies with dofs only");
                    (uu[last].cross(&body_vector(qa, k, 0)) - vv[last]) * mass[BODY_COORDINATES * k]
                },
                gsum,
            );
            for s in 0..d {
                for i in tree.path(Some(s)) {
                    for (a, b) in [(i, s), (s, i)] {
                        let (wa, wb) = (self.omega[a], other.omega[b]);
                        let pb = other.point[b];
                        let o = Self::pair_outer(sums, s, &self.point[a], &pb);
                        let t1 =
                            uu[a].dot(&wb) * wa.dot(&axial(&o)) - wb.cross(&wa).dot(&(o * uu[a]));
                        let r = h[s]
                            - gsum[s] * pb.transpose()
                            - cross_matrix(&uu[a]) * (sums.g[s] - sums.c[s] * pb.transpose())
                            + vv[a] * (sums.c2[s] - pb * sums.m[s]).transpose();
                        let t2 = r.trace() * wa.dot(&wb) - wb.dot(&(r * wa));
                        out[(a, b)] = t1 + t2;
                        if i == s {
                            break;
                        }
                    }
                }
            }
        });
    }
}

/// `out` as a d x d matrix of zeros, in its own storage when it has that shape.
pub(crate) fn zeroed(out: &mut DMatrix<f64>, d: usize) {
    if out.shape() != (d, d) {
        *out = DMatrix::zeros(d, d);
    }
    out.as_mut_slice().fill(0.0);
}

/// The dense reference of [`TreeAxes::mass_product`]: (M P_a)^T P_b.
pub(crate) fn dense_mass_product(
    pa: &DMatrix<f64>,
    pb: &DMatrix<f64>,
    mass: &DVector<f64>,
) -> DMatrix<f64> {
    let mut mp = pa.clone();
    for (mut row, &m) in mp.row_iter_mut().zip(mass.iter()) {
        row *= m;
    }
    mp.tr_mul(pb)
}
