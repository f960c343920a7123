//! Exact derivatives of the nodal reparametrisation q = F(u) at one node.
//!
//! Everything the DMOCC equations need of a node is q_n = F(u_n), the null space matrix
//! P(q_n) = DF(u_n) and the second derivatives D^2 F(u_n); the Hessian of the Lagrangian
//! also needs third derivatives contracted with one direction. All come from forward-mode
//! automatic differentiation of [`MultibodySystem::configuration`] with num-dual's
//! hyper-dual numbers: exact to rounding.
use super::separable::{self, Derivatives};
use super::system::MultibodySystem;
use nalgebra::{DMatrix, DVector};
use num_dual::{HyperDual64, HyperHyperDual64};

/// q = F(u), DF(u) and D^2 F(u) at one node.
#[derive(Clone, Debug)]
pub struct NodalKinematics {
    /// q = F(u) (n).
    pub q: DVector<f64>,
    /// P = DF(u) (n x d): column i is dF/du_i.
    pub jacobian: DMatrix<f64>,
    /// D^2 F(u) (n x d^2): column j d + k is d^2 F / du_j du_k. An empty matrix (no
    /// columns) stands for D^2 F = 0 (q itself as the coordinates).
    pub hessian: DMatrix<f64>,
}

impl NodalKinematics {
    /// Evaluates F, DF and D^2 F at u: in plain f64 through the joint factors' own
    /// derivatives when the system has no spherical joint (the separable products of `mechanics::separable`), else
    /// with d(d+1)/2 hyper-dual evaluations of F.
    pub fn new(system: &MultibodySystem, u: &[f64]) -> Self {
        if !separable::applies(system) {
            return Self::new_dual(system, u);
        }
        let (n, d) = (system.coordinates(), system.dofs());
        let mut q = DVector::zeros(n);
        let mut jacobian = DMatrix::zeros(n, d);
        let mut hessian = DMatrix::zeros(n, d * d);
        let mut work = Derivatives::new(system);
        let mut alpha = vec![0u8; d];
        work.eval(system, u, &alpha);
        q.as_mut_slice().copy_from_slice(&work.q);
        for j in 0..d {
            alpha[j] = 1;
            work.eval(system, u, &alpha);
            jacobian.column_mut(j).copy_from_slice(&work.q);
            for k in j..d {
                alpha[k] += 1;
                work.eval(system, u, &alpha);
                alpha[k] -= 1;
                hessian.column_mut(j * d + k).copy_from_slice(&work.q);
                if k != j {
                    hessian.column_mut(k * d + j).copy_from_slice(&work.q);
                }
            }
            alpha[j] = 0;
        }
        NodalKinematics {
            q,
            jacobian,
            hessian,
        }
    }

    /// Evaluates F, DF and D^2 F at u, with d(d+1)/2 hyper-dual evaluations of F (the
    /// general path, for every joint kind).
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
            hessian,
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
            hessian: DMatrix::zeros(q.len(), 0),
        }
    }

    /// D^2 F\[y\] (d x d): entry (j, k) = y . d^2 F/du_j du_k.
    pub fn hessian_contracted(&self, y: &DVector<f64>) -> DMatrix<f64> {
        let d = self.dofs();
        if self.hessian.ncols() == 0 {
            return DMatrix::zeros(d, d);
        }
        let flat = self.hessian.tr_mul(y);
        DMatrix::from_fn(d, d, |j, k| flat[j * d + k])
    }

    /// D(DF mu) (n x d): column j is sum_i mu_i d^2 F/du_i du_j.
    pub fn hessian_times(&self, mu: &DVector<f64>) -> DMatrix<f64> {
        let (n, d) = (self.q.len(), self.dofs());
        let mut out = DMatrix::zeros(n, d);
        if self.hessian.ncols() == 0 {
            return out;
        }
        for j in 0..d {
            for i in 0..d {
                if mu[i] != 0.0 {
                    out.column_mut(j)
                        .axpy(mu[i], &self.hessian.column(i * d + j), 1.0);
                }
            }
        }
        out
    }
}

/// D^3 F(u)\[mu\] contracted with y (d x d): entry (j, k) =
/// y . sum_i mu_i d^3 F / du_i du_j du_k: from the d(d+1)(d+2)/6 distinct third
/// derivatives in plain f64 when the system has no spherical joint
/// (the separable products of `mechanics::separable`), else [`third_derivative_contracted_dual`].
pub fn third_derivative_contracted(
    system: &MultibodySystem,
    u: &[f64],
    mu: &DVector<f64>,
    y: &DVector<f64>,
) -> DMatrix<f64> {
    if !separable::applies(system) {
        return third_derivative_contracted_dual(system, u, mu, y);
    }
    let d = system.dofs();
    let mut out = DMatrix::zeros(d, d);
    let mut work = Derivatives::new(system);
    let mut alpha = vec![0u8; d];
    for i in 0..d {
        for j in i..d {
            for k in j..d {
                alpha[i] += 1;
                alpha[j] += 1;
                alpha[k] += 1;
                work.eval(system, u, &alpha);
                alpha.fill(0);
                let t: f64 = work.q.iter().zip(y.iter()).map(|(a, b)| a * b).sum();
                // t = y . d^3F/du_i du_j du_k, symmetric in (i, j, k): entry (b, c) gets
                // mu_a t for every ordering (a, b, c) of the distinct permutations.
                let mut perms = [
                    (i, j, k),
                    (i, k, j),
                    (j, i, k),
                    (j, k, i),
                    (k, i, j),
                    (k, j, i),
                ];
                perms.sort_unstable();
                let mut last = None;
                for p in perms {
                    if Some(p) == last {
                        continue;
                    }
                    last = Some(p);
                    let (a, b, c) = p;
                    out[(b, c)] += mu[a] * t;
                }
            }
        }
    }
    out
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
