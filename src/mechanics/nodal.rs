//! Exact derivatives of the nodal reparametrisation q = F(u) at one node.
//!
//! Everything the DMOCC equations need of a node is q_n = F(u_n), the null space matrix
//! P(q_n) = DF(u_n) and contractions of the second derivatives D^2 F(u_n); the Hessian of
//! the Lagrangian also needs third derivatives contracted with two directions. For trees of
//! revolute, universal and fixed joints all of them come from the world joint axes
//! (`mechanics::tree_derivatives`: time and memory linear in the non-zeros of DF, no
//! n x d^2 array); systems with spherical or free joints take forward-mode automatic
//! differentiation of [`MultibodySystem::configuration`] with num-dual's hyper-dual
//! numbers. Both are exact to rounding.
use super::system::MultibodySystem;
use super::tree_derivatives::{dense_mass_product, DofTree, TreeAxes};
use nalgebra::{DMatrix, DVector};
use num_dual::{HyperDual64, HyperHyperDual64};
use std::sync::Arc;

/// How a node holds its second derivatives.
#[derive(Clone, Debug)]
enum Second {
    /// D^2 F = 0 (q itself as the coordinates).
    Zero,
    /// From the world joint axes of a revolute/universal/fixed tree.
    Tree { axes: TreeAxes, tree: Arc<DofTree> },
    /// Dense D^2 F (n x d^2, column j d + k is d^2 F / du_j du_k), from hyper-duals.
    Dense(DMatrix<f64>),
}

/// q = F(u), DF(u) and (contractions of) D^2 F(u) at one node.
#[derive(Clone, Debug)]
pub struct NodalKinematics {
    /// q = F(u) (n).
    pub q: DVector<f64>,
    /// P = DF(u) (n x d): column i is dF/du_i.
    pub jacobian: DMatrix<f64>,
    second: Second,
}

impl NodalKinematics {
    /// Evaluates F and DF at u and prepares D^2 F: from the world joint axes when the
    /// system has no spherical or free joint (O(n d) time and memory), else with
    /// d(d+1)/2 hyper-dual evaluations of F.
    pub fn new(system: &MultibodySystem, u: &[f64]) -> Self {
        let Some(tree) = system.dof_tree() else {
            return Self::new_dual(system, u);
        };
        let (n, d) = (system.coordinates(), system.dofs());
        let mut q = DVector::zeros(n);
        let mut jacobian = DMatrix::zeros(n, d);
        let axes = TreeAxes::evaluate(system, tree, u, q.as_mut_slice(), &mut jacobian);
        NodalKinematics {
            q,
            jacobian,
            second: Second::Tree {
                axes,
                tree: Arc::clone(tree),
            },
        }
    }

    /// [`NodalKinematics::new`] at another u of the same system, into this node's storage:
    /// no allocation for trees of revolute, universal and fixed joints (the hyper-dual
    /// path and the identity node are rebuilt).
    pub fn update(&mut self, system: &MultibodySystem, u: &[f64]) {
        match &mut self.second {
            Second::Tree { axes, tree } => {
                let tree = Arc::clone(tree);
                axes.evaluate_into(system, &tree, u, self.q.as_mut_slice(), &mut self.jacobian);
            }
            Second::Dense(_) => *self = Self::new_dual(system, u),
            Second::Zero => *self = Self::identity(u),
        }
    }

    /// Evaluates F, DF and D^2 F at u, with d(d+1)/2 hyper-dual evaluations of F (the
    /// general path, for every joint kind; it stores the dense n x d^2 array D^2 F).
    pub fn new_dual(system: &MultibodySystem, u: &[f64]) -> Self {
        let (n, d) = (system.coordinates(), system.dofs());
        let mut q = DVector::zeros(n);
        let mut jacobian = DMatrix::zeros(n, d);
        let mut hessian = DMatrix::zeros(n, d * d);
        let mut uh: Vec<HyperDual64> = u.iter().map(|&v| HyperDual64::from(v)).collect();
        let mut qh = vec![HyperDual64::from(0.0); n];
        if d == 0 {
            system.configuration(&uh, &mut qh);
            q.iter_mut().zip(&qh).for_each(|(a, b)| *a = b.re);
        }
        for j in 0..d {
            for k in j..d {
                uh[j].eps1 = 1.0;
                uh[k].eps2 = 1.0;
                system.configuration(&uh, &mut qh);
                uh[j].eps1 = 0.0;
                uh[k].eps2 = 0.0;
                for a in 0..n {
                    q[a] = qh[a].re;
                    jacobian[(a, j)] = qh[a].eps1;
                    jacobian[(a, k)] = qh[a].eps2;
                    hessian[(a, j * d + k)] = qh[a].eps1eps2;
                    hessian[(a, k * d + j)] = qh[a].eps1eps2;
                }
            }
        }
        NodalKinematics {
            q,
            jacobian,
            second: Second::Dense(hessian),
        }
    }

    /// Number of degrees of freedom d.
    pub fn dofs(&self) -> usize {
        self.jacobian.ncols()
    }

    /// The node of the identity map q = u: P = I, D^2F = 0 (the redundant coordinates).
    pub fn identity(q: &[f64]) -> Self {
        NodalKinematics {
            q: DVector::from_column_slice(q),
            jacobian: DMatrix::identity(q.len(), q.len()),
            second: Second::Zero,
        }
    }

    /// D^2 F(u) as a dense n x d^2 matrix (column j d + k is d^2 F / du_j du_k): for
    /// checks and small systems only (its size is cubic in the number of bodies).
    pub fn hessian(&self) -> DMatrix<f64> {
        let (n, d) = (self.q.len(), self.dofs());
        match &self.second {
            Second::Zero => DMatrix::zeros(n, d * d),
            Second::Dense(h) => h.clone(),
            Second::Tree { axes, tree } => {
                let mut out = DMatrix::zeros(n, d * d);
                for j in 0..d {
                    let mut e = DVector::zeros(d);
                    e[j] = 1.0;
                    let col = axes.hessian_times(tree, self.q.as_slice(), e.as_slice());
                    for k in 0..d {
                        out.column_mut(j * d + k).copy_from(&col.column(k));
                    }
                }
                out
            }
        }
    }

    /// D^2 F\[y\] (d x d): entry (j, k) = y . d^2 F/du_j du_k.
    pub fn hessian_contracted(&self, y: &DVector<f64>) -> DMatrix<f64> {
        let d = self.dofs();
        match &self.second {
            Second::Zero => DMatrix::zeros(d, d),
            Second::Tree { axes, tree } => {
                axes.hessian_contracted(tree, self.q.as_slice(), y.as_slice())
            }
            Second::Dense(h) => {
                let flat = h.tr_mul(y);
                DMatrix::from_fn(d, d, |j, k| flat[j * d + k])
            }
        }
    }

    /// [`NodalKinematics::hessian_contracted`] into `out` (d x d, overwritten):
    /// allocation-free after the first call on a thread for trees of revolute, universal
    /// and fixed joints.
    pub fn hessian_contracted_into(&self, y: &DVector<f64>, out: &mut DMatrix<f64>) {
        match &self.second {
            Second::Tree { axes, tree } => {
                axes.hessian_contracted_into(tree, self.q.as_slice(), y.as_slice(), out)
            }
            _ => *out = self.hessian_contracted(y),
        }
    }

    /// D(DF mu) (n x d): column j is sum_i mu_i d^2 F/du_i du_j.
    pub fn hessian_times(&self, mu: &DVector<f64>) -> DMatrix<f64> {
        let (n, d) = (self.q.len(), self.dofs());
        match &self.second {
            Second::Zero => DMatrix::zeros(n, d),
            Second::Tree { axes, tree } => {
                axes.hessian_times(tree, self.q.as_slice(), mu.as_slice())
            }
            Second::Dense(h) => {
                let mut out = DMatrix::zeros(n, d);
                for j in 0..d {
                    for i in 0..d {
                        if mu[i] != 0.0 {
                            out.column_mut(j).axpy(mu[i], &h.column(i * d + j), 1.0);
                        }
                    }
                }
                out
            }
        }
    }

    /// D^3 F(u)\[mu\] contracted with y (d x d), as [`third_derivative_contracted`] gives
    /// it, from this node's world joint axes when it has them (no second evaluation of F);
    /// `u` must be the node's own configuration.
    pub fn third_contracted(
        &self,
        system: &MultibodySystem,
        u: &[f64],
        mu: &DVector<f64>,
        y: &DVector<f64>,
    ) -> DMatrix<f64> {
        match &self.second {
            Second::Tree { axes, tree } => {
                axes.third_contracted(tree, self.q.as_slice(), mu.as_slice(), y.as_slice())
            }
            Second::Zero => DMatrix::zeros(self.dofs(), self.dofs()),
            Second::Dense(_) => third_derivative_contracted_dual(system, u, mu, y),
        }
    }

    /// [`NodalKinematics::third_contracted`] into `out` (d x d, overwritten):
    /// allocation-free after the first call on a thread for trees of revolute, universal
    /// and fixed joints.
    pub fn third_contracted_into(
        &self,
        system: &MultibodySystem,
        u: &[f64],
        mu: &DVector<f64>,
        y: &DVector<f64>,
        out: &mut DMatrix<f64>,
    ) {
        match &self.second {
            Second::Tree { axes, tree } => axes.third_contracted_into(
                tree,
                self.q.as_slice(),
                mu.as_slice(),
                y.as_slice(),
                out,
            ),
            _ => *out = self.third_contracted(system, u, mu, y),
        }
    }

    /// P^T M P' (d x d) with P = DF at this node, P' = DF at `other` and M = diag(mass).
    pub fn mass_product(&self, other: &NodalKinematics, mass: &DVector<f64>) -> DMatrix<f64> {
        match (&self.second, &other.second) {
            (Second::Tree { axes, tree }, Second::Tree { axes: ob, .. }) => axes.mass_product(
                ob,
                tree,
                mass.as_slice(),
                self.q.as_slice(),
                other.q.as_slice(),
            ),
            _ => dense_mass_product(&self.jacobian, &other.jacobian, mass),
        }
    }

    /// out += alpha P^T M P' (d x d), [`NodalKinematics::mass_product`] added in place:
    /// allocation-free after the first call on a thread for trees of revolute, universal
    /// and fixed joints.
    pub fn mass_product_add(
        &self,
        other: &NodalKinematics,
        mass: &DVector<f64>,
        alpha: f64,
        out: &mut DMatrix<f64>,
    ) {
        match (&self.second, &other.second) {
            (Second::Tree { axes, tree }, Second::Tree { axes: ob, .. }) => axes.mass_product_add(
                ob,
                tree,
                mass.as_slice(),
                self.q.as_slice(),
                other.q.as_slice(),
                alpha,
                out,
            ),
            _ => *out += self.mass_product(other, mass) * alpha,
        }
    }

    /// D(P mu)^T M P' (d x d) with P = DF at this node, P' = DF at `other`: entry (a, b) =
    /// sum_i mu_i (d^2 F/du_i du_a)^T M (dF'/du_b).
    pub fn hessian_times_mass_product(
        &self,
        mu: &DVector<f64>,
        other: &NodalKinematics,
        mass: &DVector<f64>,
    ) -> DMatrix<f64> {
        match (&self.second, &other.second) {
            (Second::Tree { axes, tree }, Second::Tree { axes: ob, .. }) => axes
                .hessian_times_mass_product(
                    ob,
                    tree,
                    mass.as_slice(),
                    self.q.as_slice(),
                    other.q.as_slice(),
                    mu.as_slice(),
                ),
            _ => dense_mass_product(&self.hessian_times(mu), &other.jacobian, mass),
        }
    }

    /// [`NodalKinematics::hessian_times_mass_product`] into `out` (d x d, overwritten):
    /// allocation-free after the first call on a thread for trees of revolute, universal
    /// and fixed joints.
    pub fn hessian_times_mass_product_into(
        &self,
        mu: &DVector<f64>,
        other: &NodalKinematics,
        mass: &DVector<f64>,
        out: &mut DMatrix<f64>,
    ) {
        match (&self.second, &other.second) {
            (Second::Tree { axes, tree }, Second::Tree { axes: ob, .. }) => axes
                .hessian_times_mass_product_into(
                    ob,
                    tree,
                    mass.as_slice(),
                    self.q.as_slice(),
                    other.q.as_slice(),
                    mu.as_slice(),
                    out,
                ),
            _ => *out = self.hessian_times_mass_product(mu, other, mass),
        }
    }
}

/// D^3 F(u)\[mu\] contracted with y (d x d): entry (j, k) =
/// y . sum_i mu_i d^3 F / du_i du_j du_k: from the world joint axes in O(n + d depth)
/// when the system has no spherical or free joint (`mechanics::tree_derivatives`), else
/// [`third_derivative_contracted_dual`].
pub fn third_derivative_contracted(
    system: &MultibodySystem,
    u: &[f64],
    mu: &DVector<f64>,
    y: &DVector<f64>,
) -> DMatrix<f64> {
    let Some(tree) = system.dof_tree() else {
        return third_derivative_contracted_dual(system, u, mu, y);
    };
    let mut q = vec![0.0; system.coordinates()];
    let axes = TreeAxes::configuration(system, u, &mut q);
    axes.third_contracted(tree, &q, mu.as_slice(), y.as_slice())
}

/// D^3 F(u)\[mu\] contracted with y (d x d): entry (j, k) =
/// y . sum_i mu_i d^3 F / du_i du_j du_k, with d(d+1)/2 evaluations of F in
/// hyper-hyper-dual numbers (eps1 along mu, eps2 along e_j, eps3 along e_k).
pub fn third_derivative_contracted_dual(
    system: &MultibodySystem,
    u: &[f64],
    mu: &DVector<f64>,
    y: &DVector<f64>,
) -> DMatrix<f64> {
    let (n, d) = (system.coordinates(), system.dofs());
    let mut out = DMatrix::zeros(d, d);
    let mut uh: Vec<HyperHyperDual64> = u
        .iter()
        .zip(mu.iter())
        .map(|(&v, &m)| HyperHyperDual64::new(v, m, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
        .collect();
    let mut qh = vec![HyperHyperDual64::from(0.0); n];
    for j in 0..d {
        for k in j..d {
            uh[j].eps2 = 1.0;
            uh[k].eps3 = 1.0;
            system.configuration(&uh, &mut qh);
            uh[j].eps2 = 0.0;
            uh[k].eps3 = 0.0;
            let v: f64 = qh
                .iter()
                .zip(y.iter())
                .map(|(a, b)| a.eps1eps2eps3 * b)
                .sum();
            out[(j, k)] = v;
            out[(k, j)] = v;
        }
    }
    out
}
