//! A set of muscle-tendon units on a model: the net generalised force sum_m r_m F_m and its
//! exact first and second derivatives on one interval of the midpoint discretisation.
use super::activation::ActivationDynamics;
use super::muscle::{FibreState, MuscleTendonUnit};
use crate::mechanics::scalar::Real;
use nalgebra::DMatrix;
use num_dual::{Dual64, HyperDual64};

/// Muscles acting on a model with `dofs` coordinates, and their activation dynamics.
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleSet {
    /// The units, in order.
    pub muscles: Vec<MuscleTendonUnit>,
    /// Activation dynamics (the same for every muscle).
    pub activation: ActivationDynamics,
    /// Number of coordinates of the model.
    pub dofs: usize,
}

/// The variables one muscle's interval force depends on, in this order: u_n at the crossed
/// coordinates, u_{n+1} at the crossed coordinates, a_n, a_{n+1} (of that muscle).
#[derive(Clone, Debug, PartialEq)]
pub struct IntervalVariables {
    /// The crossed coordinates.
    pub crossed: Vec<usize>,
}

impl IntervalVariables {
    /// Number of variables, 2 k + 2.
    pub fn len(&self) -> usize {
        2 * self.crossed.len() + 2
    }

    /// Whether there are none (never: the activations are always there).
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// One muscle's state on an interval, at its midpoint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MidpointState {
    /// Tendon force F \[N\].
    pub force: f64,
    /// Normalised fibre length, velocity, cos(alpha).
    pub fibre: FibreState<f64>,
}

impl MuscleSet {
    /// A set with the default activation dynamics.
    pub fn new(muscles: Vec<MuscleTendonUnit>, dofs: usize) -> Self {
        MuscleSet {
            muscles,
            activation: ActivationDynamics::default(),
            dofs,
        }
    }

    /// Number of muscles M.
    pub fn len(&self) -> usize {
        self.muscles.len()
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.muscles.is_empty()
    }

    /// The names, in order.
    pub fn names(&self) -> Vec<String> {
        self.muscles.iter().map(|m| m.name.clone()).collect()
    }

    /// The coordinates muscle `m` crosses and so the variables of its interval force.
    pub fn variables(&self, m: usize) -> IntervalVariables {
        IntervalVariables {
            crossed: (0..self.dofs)
                .filter(|&j| self.muscles[m].path.crosses(j))
                .collect(),
        }
    }

    /// Net generalised force sum_m r_m(u) F_m(u, du, a_m) at one instant.
    pub fn net_force(&self, u: &[f64], du: &[f64], activations: &[f64]) -> Vec<f64> {
        let mut q = vec![0.0; self.dofs];
        for (muscle, &a) in self.muscles.iter().zip(activations) {
            for (qj, v) in q.iter_mut().zip(muscle.generalised_force(u, du, a)) {
                *qj += v;
            }
        }
        q
    }

    /// Muscle m's generalised force on interval n from its variables z
    /// ([`IntervalVariables`] order), with u_{n+1/2} = (u_n + u_{n+1})/2,
    /// du = (u_{n+1} - u_n)/dt and a_{n+1/2} = (a_n + a_{n+1})/2; the coordinates it does
    /// not cross are taken from `u0`, `u1` (they do not enter).
    fn interval_generic<T: Real>(
        &self,
        m: usize,
        crossed: &[usize],
        z: &[T],
        u0: &[f64],
        u1: &[f64],
        dt: f64,
    ) -> Vec<T> {
        let k = crossed.len();
        let mut mid: Vec<T> = u0
            .iter()
            .zip(u1)
            .map(|(a, b)| T::from(0.5 * (a + b)))
            .collect();
        let mut du: Vec<T> = u0
            .iter()
            .zip(u1)
            .map(|(a, b)| T::from((b - a) / dt))
            .collect();
        for (i, &j) in crossed.iter().enumerate() {
            mid[j] = (z[i] + z[k + i]) * 0.5;
            du[j] = (z[k + i] - z[i]) / dt;
        }
        let a = (z[2 * k] + z[2 * k + 1]) * 0.5;
        self.muscles[m].generalised_force(&mid, &du, a)
    }

    fn interval_point(
        &self,
        crossed: &[usize],
        u0: &[f64],
        u1: &[f64],
        a0: f64,
        a1: f64,
    ) -> Vec<f64> {
        let mut z: Vec<f64> = crossed.iter().map(|&j| u0[j]).collect();
        z.extend(crossed.iter().map(|&j| u1[j]));
        z.push(a0);
        z.push(a1);
        z
    }

    /// Muscle m's generalised force Q_m (d entries) on interval n: r_m F_m at the midpoint
    /// (spec: tau_n = sum_m r_m F_m(l_MT(u_{n+1/2}), -r_m . du, a_{n+1/2})).
    pub fn interval_force(
        &self,
        m: usize,
        u0: &[f64],
        u1: &[f64],
        a0: f64,
        a1: f64,
        dt: f64,
    ) -> Vec<f64> {
        let v = self.variables(m);
        let z = self.interval_point(&v.crossed, u0, u1, a0, a1);
        self.interval_generic(m, &v.crossed, &z, u0, u1, dt)
    }

    /// Q_m and its Jacobian dQ_m/dz (d x (2k + 2), columns in [`IntervalVariables`] order),
    /// by the chain rule through Q = r(u) F(l(u), -r . du, a) at the midpoint
    /// ([`super::interval_derivatives`]): k dual evaluations of the path and three of the
    /// force curves.
    pub fn interval_jacobian(
        &self,
        m: usize,
        u0: &[f64],
        u1: &[f64],
        a0: f64,
        a1: f64,
        dt: f64,
    ) -> (Vec<f64>, DMatrix<f64>) {
        let v = self.variables(m);
        let (mid, du) = midpoint(u0, u1, dt);
        let (q, jac) = super::interval_derivatives::jacobian_at_midpoint(
            &self.muscles[m],
            &v.crossed,
            &mid,
            &du,
            0.5 * (a0 + a1),
        );
        let k = v.crossed.len();
        (
            q,
            super::interval_derivatives::to_interval_columns(&jac, k, dt),
        )
    }

    /// [`MuscleSet::interval_jacobian`] by one dual evaluation of the whole force per
    /// variable (2k + 2 of them): the reference the chain rule is tested against.
    pub fn interval_jacobian_by_duals(
        &self,
        m: usize,
        u0: &[f64],
        u1: &[f64],
        a0: f64,
        a1: f64,
        dt: f64,
    ) -> (Vec<f64>, DMatrix<f64>) {
        let v = self.variables(m);
        let z = self.interval_point(&v.crossed, u0, u1, a0, a1);
        let mut jac = DMatrix::zeros(self.dofs, z.len());
        let mut value = vec![0.0; self.dofs];
        for c in 0..z.len() {
            let mut zd: Vec<Dual64> = z.iter().map(|&x| Dual64::from(x)).collect();
            zd[c].eps = 1.0;
            let q = self.interval_generic(m, &v.crossed, &zd, u0, u1, dt);
            for (j, qj) in q.iter().enumerate() {
                jac[(j, c)] = qj.eps;
                value[j] = qj.re;
            }
        }
        (value, jac)
    }

    /// The Hessian of lambda . Q_m in z ((2k + 2) x (2k + 2), symmetric), by the chain
    /// rule through Q = r(u) F(l(u), -r(u) . du, a) at the midpoint
    /// ([`super::interval_derivatives`]): k(k + 1)/2 hyper-dual evaluations of the path and
    /// six of the force curves.
    // The interval's state (u_n, u_{n+1}, a_n, a_{n+1}, dt) is passed as it is everywhere
    // in this file, plus the multipliers.
    #[allow(clippy::too_many_arguments)]
    pub fn interval_hessian(
        &self,
        m: usize,
        u0: &[f64],
        u1: &[f64],
        a0: f64,
        a1: f64,
        dt: f64,
        lambda: &[f64],
    ) -> DMatrix<f64> {
        let v = self.variables(m);
        let (mid, du) = midpoint(u0, u1, dt);
        let h = super::interval_derivatives::hessian_at_midpoint(
            &self.muscles[m],
            &v.crossed,
            &mid,
            &du,
            0.5 * (a0 + a1),
            lambda,
        );
        super::interval_derivatives::to_interval_variables(&h, v.crossed.len(), dt)
    }

    /// [`MuscleSet::interval_hessian`] by one hyper-dual evaluation of the whole force per
    /// pair of variables ((2k + 2)(2k + 3)/2 of them): the reference the chain rule is
    /// tested against.
    #[allow(clippy::too_many_arguments)]
    pub fn interval_hessian_by_hyper_duals(
        &self,
        m: usize,
        u0: &[f64],
        u1: &[f64],
        a0: f64,
        a1: f64,
        dt: f64,
        lambda: &[f64],
    ) -> DMatrix<f64> {
        let v = self.variables(m);
        let z = self.interval_point(&v.crossed, u0, u1, a0, a1);
        let n = z.len();
        let mut h = DMatrix::zeros(n, n);
        for i in 0..n {
            for j in 0..=i {
                let mut zd: Vec<HyperDual64> = z.iter().map(|&x| HyperDual64::from(x)).collect();
                zd[i].eps1 = 1.0;
                zd[j].eps2 = 1.0;
                let q = self.interval_generic(m, &v.crossed, &zd, u0, u1, dt);
                let s: f64 = q.iter().zip(lambda).map(|(qj, l)| qj.eps1eps2 * l).sum();
                h[(i, j)] = s;
                h[(j, i)] = s;
            }
        }
        h
    }

    /// Muscle m's force and fibre state at the midpoint of an interval.
    pub fn midpoint_state(
        &self,
        m: usize,
        u0: &[f64],
        u1: &[f64],
        a0: f64,
        a1: f64,
        dt: f64,
    ) -> MidpointState {
        let (mid, du) = midpoint(u0, u1, dt);
        let (force, fibre) = self.muscles[m].state(&mid, &du, 0.5 * (a0 + a1));
        MidpointState { force, fibre }
    }

    /// Net generalised force on an interval, sum_m Q_m.
    pub fn interval_net_force(
        &self,
        u0: &[f64],
        u1: &[f64],
        a0: &[f64],
        a1: &[f64],
        dt: f64,
    ) -> Vec<f64> {
        let mut q = vec![0.0; self.dofs];
        for m in 0..self.len() {
            for (qj, v) in q
                .iter_mut()
                .zip(self.interval_force(m, u0, u1, a0[m], a1[m], dt))
            {
                *qj += v;
            }
        }
        q
    }
}

/// The midpoint u_{n+1/2} = (u_n + u_{n+1})/2 and the rate (u_{n+1} - u_n)/dt.
fn midpoint(u0: &[f64], u1: &[f64], dt: f64) -> (Vec<f64>, Vec<f64>) {
    let mid = u0.iter().zip(u1).map(|(a, b)| 0.5 * (a + b)).collect();
    let du = u0.iter().zip(u1).map(|(a, b)| (b - a) / dt).collect();
    (mid, du)
}
