//! What a solution reports without assembly by the user: the time grid, joint coordinates
//! and torques, momenta, energies, body-point positions and body orientations at every
//! node, and the quality section, for both transcriptions.
//!
//! The momenta are the forced discrete Legendre transforms in the joint coordinates,
//! pi_0 = -DF(u_0)^T D1 L_d(q_0, q_1) - dt/2 B_0^T F_0 and
//! pi_n = DF(u_n)^T D2 L_d(q_{n-1}, q_n) + dt/2 B_n^T F_{n-1} (n = 1..N), with the interval
//! forces F_n = tau_n - C (u_{n+1} - u_n)/dt (C the joint dampers) and B_n the map of the
//! controls onto the joint coordinates: the identity for the reduced transcription (tau
//! conjugate to u), DF(u_n) = P(q_n) B_n for the redundant one (tau conjugate to the
//! director-built null space P). (Reading a redundant solution's torques as joint torques,
//! B = I, is wrong wherever B differs from I: at spherical and free joints.)
//!
//! The energies are those of the quality section ([`crate::ocp::quality`]): the total
//! E_n = T_n + V_n at the ends from the forced transforms, inside from the mean of the
//! unforced left and right transforms, the potential V_n = V(q_n) + V_s(u_n) (gravity and
//! springs), the kinetic T_n = E_n - V_n = 1/2 pi^T (DF^T M DF)^{-1} pi, and the cumulative
//! work W_n of the controls and dampers; E_N - E_0 = W_N is the discrete work-energy
//! balance.
use super::problem::OptimalControlProblem;
use super::quality::Forcing;
use super::solve::{OcpSolution, TranscriptionKind};
use crate::mechanics::{BodyPoint, ReducedDynamics};
use nalgebra::{DVector, Matrix3, Vector3};

/// The energies along a solution, one value per node n = 0..N \[J\].
#[derive(Clone, Debug, PartialEq)]
pub struct Energies {
    /// Kinetic energy T_n.
    pub kinetic: Vec<f64>,
    /// Potential energy V_n (gravity and joint springs).
    pub potential: Vec<f64>,
    /// Total energy E_n = T_n + V_n.
    pub total: Vec<f64>,
    /// Work W_n of the controls and dampers from t_0 to t_n (W_0 = 0).
    pub work: Vec<f64>,
}

/// Everything a solution reports at its nodes, in SI units (see the module docs for the
/// definitions): what [`OcpSolution::report`] returns.
#[derive(Clone, Debug, PartialEq)]
pub struct SolutionReport {
    /// Node times t_n = n dt, n = 0..N \[s\].
    pub t: Vec<f64>,
    /// Joint coordinates u_0..u_N \[rad or m\].
    pub u: Vec<Vec<f64>>,
    /// Controls tau_0..tau_{N-1} (piecewise constant per interval) \[N m or N\], conjugate
    /// to u (reduced) or to the director-built null space (redundant).
    pub tau: Vec<Vec<f64>>,
    /// Momenta pi_0..pi_N conjugate to u \[N m s or N s\].
    pub momenta: Vec<Vec<f64>>,
    /// Energies and work.
    pub energies: Energies,
    /// The positions of the problem's target points at every node, one path per point
    /// (empty without a point target) \[m\].
    pub target_paths: Vec<Vec<Vector3<f64>>>,
    /// Every body's orientation at every node: `orientations[n][k]` is the rotation of
    /// body k's geometry frame, R = \[d_1 d_2 d_3\] A^T.
    pub orientations: Vec<Vec<Matrix3<f64>>>,
    /// The discretisation-quality section.
    pub quality: super::quality::Quality,
}

impl OcpSolution {
    /// The node times t_n = n dt, n = 0..N \[s\].
    pub fn times(&self) -> Vec<f64> {
        let dt = self.trajectory.dt;
        (0..=self.trajectory.intervals())
            .map(|n| n as f64 * dt)
            .collect()
    }

    /// The joint coordinates u_0..u_N \[rad; m for a free joint's translations\].
    pub fn coordinates(&self) -> &[Vec<f64>] {
        &self.trajectory.u
    }

    /// The controls tau_0..tau_{N-1} \[N m; N for a free joint's translations\].
    pub fn torques(&self) -> &[Vec<f64>] {
        &self.trajectory.tau
    }

    /// The momenta pi_0..pi_N conjugate to the joint coordinates (the forced discrete
    /// Legendre transforms of the module docs, for the transcription the solution came
    /// from) \[N m s\].
    pub fn momenta(&self, problem: &OptimalControlProblem) -> Vec<Vec<f64>> {
        momenta(problem, &self.trajectory, self.transcription.forcing())
    }

    /// Kinetic, potential and total energy and the work at every node.
    pub fn energies(&self, problem: &OptimalControlProblem) -> Energies {
        let system = &problem.system;
        let it = &self.trajectory;
        let potential: Vec<f64> = it
            .nodes
            .iter()
            .zip(&it.u)
            .map(|(node, u)| system.potential(node.q.as_slice()) + system.spring_energy(u))
            .collect();
        let (total, work) = if self.quality.energy.len() == potential.len() {
            (self.quality.energy.clone(), self.quality.work.clone())
        } else {
            super::quality::energy_and_work(problem, it, self.transcription.forcing())
        };
        Energies {
            kinetic: total.iter().zip(&potential).map(|(e, v)| e - v).collect(),
            potential,
            total,
            work,
        }
    }

    /// The position of `point` at every node \[m\].
    pub fn point_positions(&self, point: &BodyPoint) -> Vec<Vector3<f64>> {
        self.trajectory
            .nodes
            .iter()
            .map(|node| point.position(node.q.as_slice()))
            .collect()
    }

    /// The rotation R = \[d_1 d_2 d_3\] A^T of every body's geometry frame at every node:
    /// `orientations(problem)[n][k]`.
    pub fn orientations(&self, problem: &OptimalControlProblem) -> Vec<Vec<Matrix3<f64>>> {
        let system = &problem.system;
        self.trajectory
            .nodes
            .iter()
            .map(|node| {
                (0..system.bodies().len())
                    .map(|k| {
                        crate::mechanics::kinematics::geometry_rotation(
                            system,
                            node.q.as_slice(),
                            k,
                        )
                    })
                    .collect()
            })
            .collect()
    }

    /// Everything at once: time grid, coordinates, controls, momenta, energies, the target
    /// points' paths, the body orientations and the quality section.
    pub fn report(&self, problem: &OptimalControlProblem) -> SolutionReport {
        SolutionReport {
            t: self.times(),
            u: self.trajectory.u.clone(),
            tau: self.trajectory.tau.clone(),
            momenta: self.momenta(problem),
            energies: self.energies(problem),
            target_paths: problem
                .target
                .points()
                .iter()
                .map(|(p, _)| self.point_positions(p))
                .collect(),
            orientations: self.orientations(problem),
            quality: self.quality.clone(),
        }
    }
}

impl TranscriptionKind {
    /// The transcription's name in the scenario files: `reduced`, `redundant` or `multipliers`.
    pub fn name(self) -> &'static str {
        match self {
            TranscriptionKind::Reduced => "reduced",
            TranscriptionKind::Redundant => "redundant",
            TranscriptionKind::Multipliers => "multipliers",
        }
    }
}

/// The forced momenta pi_0..pi_N of a trajectory whose controls act by `forcing` (see the
/// module docs): pi_0 = Pi_0^- - dt/2 B_0^T F_0, pi_n = Pi_n^+ + dt/2 B_n^T F_{n-1}, with
/// Pi^-, Pi^+ the unforced left and right transforms (L_d and springs only).
pub fn momenta(
    problem: &OptimalControlProblem,
    it: &super::Iterate,
    forcing: Forcing,
) -> Vec<Vec<f64>> {
    let system = &problem.system;
    let (n, d, dt) = (it.intervals(), problem.dofs(), it.dt);
    let force = |k: usize| super::quality::interval_force(system, it, k);
    let unforced = super::Iterate::new(problem, it.u.clone(), vec![vec![0.0; d]; n]);
    let plain = ReducedDynamics {
        damping: DVector::zeros(d),
        ..ReducedDynamics::new(system)
    };
    let transforms = unforced.momenta(&plain);
    transforms
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let p = DVector::from_column_slice(p);
            let (sign, interval) = if k == 0 { (-1.0, 0) } else { (1.0, k - 1) };
            let b = super::quality::forcing_map(system, &it.nodes[k], forcing);
            let pi = p + b.tr_mul(&force(interval)) * (sign * 0.5 * dt);
            pi.as_slice().to_vec()
        })
        .collect()
}
