//! One point of the NLP read as a discrete trajectory, with the nodal kinematics that every
//! constraint and criterion shares (computed once per new x).
use super::problem::OptimalControlProblem;
use super::variables::{Layout, Var};
use crate::mechanics::{Neighbourhood, NodalKinematics, ReducedDynamics, ReducedTerm};
use std::any::Any;
use std::sync::{Arc, OnceLock};

/// The discrete trajectory at an NLP point.
#[derive(Clone, Debug)]
pub struct Iterate {
    /// Time step dt.
    pub dt: f64,
    /// u_0..u_N.
    pub u: Vec<Vec<f64>>,
    /// tau_0..tau_{N-1}.
    pub tau: Vec<Vec<f64>>,
    /// q_n = F(u_n), DF(u_n), D^2F(u_n) for n = 0..N.
    pub nodes: Vec<NodalKinematics>,
    /// Per-iterate data that a criterion term computes once and reuses in its value,
    /// gradient and Hessian at this point (filled on first use; see
    /// [`Iterate::criterion_cache`]). Change `u` or `tau` only through [`Iterate::new`] or
    /// [`Iterate::update_from_x`]: both start with an empty cache.
    /// Internal: reached only through [`Iterate::criterion_cache`].
    pub(crate) term_cache: OnceLock<Arc<dyn Any + Send + Sync>>,
}

impl Iterate {
    /// Reads x through the layout (u_0 from the problem when fixed).
    pub fn from_x(problem: &OptimalControlProblem, layout: &Layout, x: &[f64]) -> Self {
        let (d, n) = (layout.dofs, layout.intervals);
        let u: Vec<Vec<f64>> = (0..=n)
            .map(|k| {
                (0..d)
                    .map(|i| match layout.index(Var::U(k, i)) {
                        Some(j) => x[j],
                        None => problem.initial.u[i],
                    })
                    .collect()
            })
            .collect();
        let tau = (0..n)
            .map(|k| {
                (0..d)
                    .map(|i| x[layout.index(Var::Tau(k, i)).expect("torques are variables")])
                    .collect()
            })
            .collect();
        Self::new(problem, u, tau)
    }

    /// This iterate moved to another x of the same problem and layout, in place: u, tau
    /// and the nodal kinematics are overwritten and the criterion cache is emptied; no
    /// allocation for trees of revolute, universal and fixed joints. The result equals
    /// [`Iterate::from_x`] at x.
    pub fn update_from_x(&mut self, problem: &OptimalControlProblem, layout: &Layout, x: &[f64]) {
        for (k, (un, node)) in self.u.iter_mut().zip(&mut self.nodes).enumerate() {
            for (i, v) in un.iter_mut().enumerate() {
                *v = match layout.index(Var::U(k, i)) {
                    Some(j) => x[j],
                    None => problem.initial.u[i],
                };
            }
            node.update(&problem.system, un);
        }
        for (k, tn) in self.tau.iter_mut().enumerate() {
            for (i, v) in tn.iter_mut().enumerate() {
                *v = x[layout.index(Var::Tau(k, i)).expect("torques are variables")];
            }
        }
        self.term_cache = OnceLock::new();
    }

    /// The torques of a trajectory alone (no nodes): what criteria of the torques read.
    pub fn of_torques(dt: f64, tau: Vec<Vec<f64>>) -> Self {
        Iterate {
            dt,
            u: Vec::new(),
            tau,
            nodes: Vec::new(),
            term_cache: OnceLock::new(),
        }
    }

    /// A trajectory from its nodes and torques.
    pub fn new(problem: &OptimalControlProblem, u: Vec<Vec<f64>>, tau: Vec<Vec<f64>>) -> Self {
        let nodes = u
            .iter()
            .map(|un| NodalKinematics::new(&problem.system, un))
            .collect();
        Iterate {
            dt: problem.dt(),
            u,
            tau,
            nodes,
            term_cache: OnceLock::new(),
        }
    }

    /// The data of type `T` cached on this iterate, computed by `make` on first use; None
    /// when the cache already holds data of another type (another criterion term's).
    pub fn criterion_cache<T: Any + Send + Sync>(
        &self,
        make: impl FnOnce() -> T,
    ) -> Option<Arc<T>> {
        let any = self
            .term_cache
            .get_or_init(|| Arc::new(make()) as Arc<dyn Any + Send + Sync>)
            .clone();
        any.downcast::<T>().ok()
    }

    /// Writes the trajectory into x through the layout.
    pub fn to_x(&self, layout: &Layout, x: &mut [f64]) {
        for (k, un) in self.u.iter().enumerate() {
            for (i, &v) in un.iter().enumerate() {
                if let Some(j) = layout.index(Var::U(k, i)) {
                    x[j] = v;
                }
            }
        }
        for (k, tn) in self.tau.iter().enumerate() {
            for (i, &v) in tn.iter().enumerate() {
                x[layout.index(Var::Tau(k, i)).expect("torques are variables")] = v;
            }
        }
    }

    /// Number of intervals N.
    pub fn intervals(&self) -> usize {
        self.tau.len()
    }

    /// The neighbourhood of node n that `term` reads.
    pub fn around(&self, n: usize, term: &ReducedTerm) -> Neighbourhood<'_> {
        let mut at = Neighbourhood::default();
        for z in term.node_offsets() {
            let k = (n as isize + z) as usize;
            at.nodes[(z + 1) as usize] = Some(&self.nodes[k]);
            at.u[(z + 1) as usize] = Some(&self.u[k]);
        }
        if at.nodes[1].is_none() {
            at.nodes[1] = Some(&self.nodes[n]);
            at.u[1] = Some(&self.u[n]);
        }
        for &(z, _) in &term.torque {
            let k = (n as isize + z) as usize;
            at.tau[(z + 1) as usize] = Some(&self.tau[k]);
        }
        at
    }

    /// The discrete momenta pi_0 (left transform) and pi_1..pi_N (right transforms).
    pub fn momenta(&self, dynamics: &ReducedDynamics) -> Vec<Vec<f64>> {
        let left = ReducedTerm::left_momentum(self.dt);
        let right = ReducedTerm::right_momentum(self.dt);
        (0..=self.intervals())
            .map(|n| {
                let term = if n == 0 { &left } else { &right };
                dynamics
                    .evaluate(term, &self.around(n, term))
                    .value
                    .as_slice()
                    .to_vec()
            })
            .collect()
    }
}

/// The momentum term whose value is pi_n: the left transform at n = 0, the right one after.
pub fn momentum_term(n: usize, dt: f64) -> ReducedTerm {
    if n == 0 {
        ReducedTerm::left_momentum(dt)
    } else {
        ReducedTerm::right_momentum(dt)
    }
}
