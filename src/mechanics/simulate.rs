//! Forward simulation with the reduced midpoint variational integrator.
//!
//! Given u_0, the generalised momentum pi_0 and the torques tau_0..tau_{N-1}, the left
//! Legendre transform  pi_0 = - P_0^T D1 L_d(q_0, q_1) - dt/2 tau_0  gives u_1, then the
//! reduced DEL at n = 1..N-1 gives u_{n+1}, each by Newton's method on the d unknowns.
use super::equations_of_motion::{Neighbourhood, ReducedDynamics, ReducedTerm};
use super::nodal::NodalKinematics;
use super::system::MultibodySystem;
use nalgebra::{DMatrix, DVector};
use thiserror::Error;

/// Newton settings of [`simulate`].
#[derive(Clone, Debug, PartialEq)]
pub struct NewtonSettings {
    /// Converged when the Newton step's largest entry is at most this \[rad\]. Default 1e-13.
    pub step_tolerance: f64,
    /// Most Newton iterations per time step. Default 25.
    pub max_iterations: usize,
}

impl Default for NewtonSettings {
    fn default() -> Self {
        NewtonSettings {
            step_tolerance: 1e-13,
            max_iterations: 25,
        }
    }
}

/// Why a simulation stopped.
#[derive(Debug, Error, PartialEq)]
pub enum SimulationError {
    /// Newton's method did not converge at a step.
    #[error("Newton's method did not converge at step {step} (from t_{step} to t_{next}) after {iterations} iterations; last step norm {last_step:e}", next = step + 1)]
    NoConvergence {
        /// The step n (solving for u_{n+1}).
        step: usize,
        /// Iterations spent.
        iterations: usize,
        /// Norm of the last Newton step.
        last_step: f64,
    },
    /// The iteration matrix is singular.
    #[error("singular iteration matrix at step {step}")]
    Singular {
        /// The step n.
        step: usize,
    },
    /// Inputs of the wrong size.
    #[error("{0}")]
    Dimension(String),
}

/// A discrete trajectory: configurations at the nodes and the momenta there.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// Time step \[s\].
    pub dt: f64,
    /// u_0..u_N.
    pub u: Vec<Vec<f64>>,
    /// pi_0 (given) and the right momenta pi_1..pi_N.
    pub momentum: Vec<Vec<f64>>,
}

/// Simulates N = `torques.len()` steps of the reduced variational integrator.
pub fn simulate(
    system: &MultibodySystem,
    dt: f64,
    u0: &[f64],
    pi0: &[f64],
    torques: &[Vec<f64>],
    settings: &NewtonSettings,
) -> Result<Trajectory, SimulationError> {
    let d = system.dofs();
    if u0.len() != d || pi0.len() != d || torques.iter().any(|t| t.len() != d) {
        return Err(SimulationError::Dimension(format!(
            "u0, pi0 and every torque need {d} entries"
        )));
    }
    let dynamics = ReducedDynamics::new(system);
    let left = ReducedTerm::left_momentum(dt);
    let del = ReducedTerm::discrete_euler_lagrange(dt);
    let right = ReducedTerm::right_momentum(dt);
    let mut u: Vec<Vec<f64>> = vec![u0.to_vec()];
    let mut nodes = vec![NodalKinematics::new(system, u0)];
    let target = DVector::from_column_slice(pi0);
    let zero = DVector::zeros(d);
    for step in 0..torques.len() {
        // The momentum at the current node: given at t_0, the right transform after.
        let pi_now = if step == 0 {
            target.clone()
        } else {
            let at = Neighbourhood {
                nodes: [Some(&nodes[step - 1]), Some(&nodes[step]), None],
                u: [Some(&u[step - 1]), Some(&u[step]), None],
                tau: [Some(&torques[step - 1]), None],
            };
            dynamics.evaluate(&right, &at).value
        };
        let mut guess = predictor(
            system,
            &dynamics,
            &nodes[step],
            &u[step],
            &pi_now,
            &torques[step],
            dt,
        );
        let mut last_step = f64::INFINITY;
        let mut converged = false;
        for _ in 0..settings.max_iterations {
            let unknown = NodalKinematics::new(system, &guess);
            let (e, rhs) = if step == 0 {
                let at = Neighbourhood {
                    nodes: [None, Some(&nodes[0]), Some(&unknown)],
                    u: [None, Some(&u[0]), Some(&guess)],
                    tau: [None, Some(&torques[0])],
                };
                (dynamics.evaluate(&left, &at), &target)
            } else {
                let at = Neighbourhood {
                    nodes: [Some(&nodes[step - 1]), Some(&nodes[step]), Some(&unknown)],
                    u: [Some(&u[step - 1]), Some(&u[step]), Some(&guess)],
                    tau: [Some(&torques[step - 1]), Some(&torques[step])],
                };
                (dynamics.evaluate(&del, &at), &zero)
            };
            let jac = &e
                .du
                .iter()
                .find(|(z, _)| *z == 1)
                .expect("depends on u_{n+1}")
                .1;
            let delta = jac
                .clone()
                .lu()
                .solve(&(e.value - rhs))
                .ok_or(SimulationError::Singular { step })?;
            for (g, dl) in guess.iter_mut().zip(delta.iter()) {
                *g -= dl;
            }
            last_step = delta.amax();
            if !last_step.is_finite() {
                break;
            }
            let scale = 1.0 + guess.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            if last_step <= settings.step_tolerance * scale {
                converged = true;
                break;
            }
        }
        if !converged {
            return Err(SimulationError::NoConvergence {
                step,
                iterations: settings.max_iterations,
                last_step,
            });
        }
        nodes.push(NodalKinematics::new(system, &guess));
        u.push(guess);
    }
    let mut momentum = vec![pi0.to_vec()];
    for n in 1..u.len() {
        let at = Neighbourhood {
            nodes: [Some(&nodes[n - 1]), Some(&nodes[n]), None],
            u: [Some(&u[n - 1]), Some(&u[n]), None],
            tau: [Some(&torques[n - 1]), None],
        };
        momentum.push(dynamics.evaluate(&right, &at).value.as_slice().to_vec());
    }
    Ok(Trajectory { dt, u, momentum })
}

/// The explicit predictor of u_{n+1} from the left transform linearised at u_n:
/// P^T M P (u_{n+1} - u_n)/dt = pi_n + dt/2 (tau_n - P^T grad V - K (u_n - u_r)).
/// It starts Newton in the basin of the physical root even for large steps, where the
/// implicit step has several roots.
fn predictor(
    system: &MultibodySystem,
    dynamics: &ReducedDynamics,
    node: &NodalKinematics,
    u: &[f64],
    pi: &DVector<f64>,
    tau: &[f64],
    dt: f64,
) -> Vec<f64> {
    let mut force =
        DVector::from_column_slice(tau) - node.jacobian.tr_mul(&dynamics.potential_gradient);
    for i in 0..u.len() {
        force[i] -= dynamics.stiffness[i] * (u[i] - dynamics.rest[i]);
    }
    let rhs = pi + force * (0.5 * dt);
    match system.reduced_mass(node).cholesky() {
        Some(c) => {
            let v = c.solve(&rhs);
            u.iter().zip(v.iter()).map(|(a, b)| a + dt * b).collect()
        }
        None => u.to_vec(),
    }
}

impl MultibodySystem {
    /// The reduced mass matrix P^T M P (d x d) at a node.
    pub fn reduced_mass(&self, node: &NodalKinematics) -> DMatrix<f64> {
        node.mass_product(node, &DVector::from_vec(self.mass_diagonal()))
    }

    /// Total energy at a node of a discrete trajectory,
    /// E = 1/2 pi^T (P^T M P)^{-1} pi + V(F(u)) + V_s(u).
    pub fn discrete_energy(&self, u: &[f64], pi: &[f64]) -> f64 {
        let node = NodalKinematics::new(self, u);
        let mred = self.reduced_mass(&node);
        let p = DVector::from_column_slice(pi);
        let w = mred
            .cholesky()
            .map(|c| c.solve(&p))
            .unwrap_or_else(|| p.clone());
        0.5 * p.dot(&w) + self.potential(node.q.as_slice()) + self.spring_energy(u)
    }

    /// Spring energy V_s(u) = 1/2 (u - u_r)^T K (u - u_r).
    pub fn spring_energy(&self, u: &[f64]) -> f64 {
        match self.springs() {
            None => 0.0,
            Some(s) => u
                .iter()
                .zip(&s.rest)
                .zip(&s.stiffness)
                .map(|((u, r), k)| 0.5 * k * (u - r) * (u - r))
                .sum(),
        }
    }

    /// The continuous equations of motion in the generalised coordinates:
    /// P^T M P udd = tau - P^T M D^2F\[udot, udot\] - P^T grad V - K (u - u_r) - C udot.
    pub fn acceleration(&self, u: &[f64], udot: &[f64], tau: &[f64]) -> Vec<f64> {
        let node = NodalKinematics::new(self, u);
        let d = self.dofs();
        let m = DVector::from_vec(self.mass_diagonal());
        let v = DVector::from_column_slice(udot);
        // D^2F[udot, udot] = D(DF udot) udot.
        let quad = node.hessian_times(&v) * &v;
        let grad_v = DVector::from_vec(self.potential_gradient());
        let mut rhs = DVector::from_column_slice(tau)
            - node.jacobian.tr_mul(&(quad.component_mul(&m) + grad_v));
        if let Some(s) = self.springs() {
            for i in 0..d {
                rhs[i] -= s.stiffness[i] * (u[i] - s.rest[i]) + s.damping[i] * udot[i];
            }
        }
        let mred = self.reduced_mass(&node);
        mred.lu()
            .solve(&rhs)
            .expect("the reduced mass matrix is positive definite")
            .as_slice()
            .to_vec()
    }
}
