//! Forward-mode automatic differentiation of a node function f(z), z the node's local
//! variables (ordered as [`Reads::variables`]):
//!
//! - values f(z) in f64;
//! - the Jacobian df/dz, column j from one evaluation in dual numbers z + eps e_j
//!   (m evaluations for m local variables);
//! - the contracted Hessian sum_r w_r d^2 f_r/dz_j dz_k, entry (j, k) from one evaluation
//!   in hyper-dual numbers z + eps1 e_j + eps2 e_k (m (m + 1)/2 evaluations).
//!
//! Every derivative is exact to rounding (no step size).
use super::values::{NodeValues, Reads};
use crate::mechanics::scalar::Real;
use crate::mechanics::MultibodySystem;
use crate::ocp::iterate::Iterate;
use crate::ocp::variables::Var;
use nalgebra::DMatrix;
use num_dual::{Dual64, HyperDual64};
use std::fmt::Debug;

/// A vector function of one node's values, evaluable in the three scalar types the
/// derivatives need (the object-safe form of the generic user traits).
pub(crate) trait NodeFunction: Debug + Send + Sync {
    fn name(&self) -> String;
    fn reads(&self) -> Reads;
    fn rows(&self) -> usize;
    fn eval_f64(&self, v: &NodeValues<'_, f64>, out: &mut [f64]);
    fn eval_dual(&self, v: &NodeValues<'_, Dual64>, out: &mut [Dual64]);
    fn eval_hyper(&self, v: &NodeValues<'_, HyperDual64>, out: &mut [HyperDual64]);
}

/// One node of an iterate at which a node function is evaluated.
pub(crate) struct Site<'a> {
    pub system: &'a MultibodySystem,
    pub node: usize,
    pub intervals: usize,
    pub dt: f64,
    pub reads: Reads,
    /// The local variables' names.
    pub vars: Vec<Var>,
    /// Their values.
    pub z: Vec<f64>,
}

impl<'a> Site<'a> {
    /// The local variables of node `node` of `it` for a function reading `reads`.
    pub fn new(system: &'a MultibodySystem, it: &Iterate, node: usize, reads: Reads) -> Self {
        let vars = reads.variables(node, system.dofs());
        let z = vars
            .iter()
            .map(|v| match *v {
                Var::U(m, i) => it.u[m][i],
                Var::Tau(m, i) => it.tau[m][i],
            })
            .collect();
        Site {
            system,
            node,
            intervals: it.intervals(),
            dt: it.dt,
            reads,
            vars,
            z,
        }
    }

    fn values_in<'b, D: Real>(&'b self, z: &'b [D]) -> NodeValues<'b, D> {
        NodeValues::new(
            self.system,
            self.node,
            self.intervals,
            self.dt,
            &self.reads,
            z,
        )
    }

    /// f(z).
    pub fn value(&self, f: &dyn NodeFunction) -> Vec<f64> {
        let mut out = vec![0.0; f.rows()];
        f.eval_f64(&self.values_in(&self.z), &mut out);
        out
    }

    /// df/dz (rows x m).
    pub fn jacobian(&self, f: &dyn NodeFunction) -> DMatrix<f64> {
        let m = self.z.len();
        let mut jac = DMatrix::zeros(f.rows(), m);
        let mut z: Vec<Dual64> = self.z.iter().map(|&v| Dual64::from(v)).collect();
        let mut out = vec![Dual64::from(0.0); f.rows()];
        for j in 0..m {
            z[j].eps = 1.0;
            f.eval_dual(&self.values_in(&z), &mut out);
            z[j].eps = 0.0;
            for (r, o) in out.iter().enumerate() {
                jac[(r, j)] = o.eps;
            }
        }
        jac
    }

    /// sum_r w_r d^2 f_r/dz dz (m x m, symmetric).
    pub fn hessian(&self, f: &dyn NodeFunction, weights: &[f64]) -> DMatrix<f64> {
        let m = self.z.len();
        let mut h = DMatrix::zeros(m, m);
        let mut z: Vec<HyperDual64> = self.z.iter().map(|&v| HyperDual64::from(v)).collect();
        let mut out = vec![HyperDual64::from(0.0); f.rows()];
        for j in 0..m {
            for k in j..m {
                z[j].eps1 = 1.0;
                z[k].eps2 = 1.0;
                f.eval_hyper(&self.values_in(&z), &mut out);
                z[j].eps1 = 0.0;
                z[k].eps2 = 0.0;
                let v: f64 = out.iter().zip(weights).map(|(o, w)| o.eps1eps2 * w).sum();
                h[(j, k)] = v;
                h[(k, j)] = v;
            }
        }
        h
    }
}
