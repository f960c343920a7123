//! The reduced, forced discrete Euler-Lagrange equations and discrete momenta, with their
//! exact first and second derivatives with respect to the local variables.
//!
//! With q_n = F(u_n), P_n = DF(u_n), the midpoint L_d and joint torques tau_n constant on
//! \[t_n, t_{n+1}\] (their discrete forces f^-_n = f^+_n = dt/2 tau_n in the generalised
//! coordinates), the quantities of DMOCC are all of the form
//!
//!   e_n = P_n^T ( sum_z alpha_z M q_{n+z} + beta grad V ) + spring, damper and torque
//!   terms linear in u and tau,
//!
//! namely (the paper's eq. 5 and the forced discrete Legendre transforms)
//! - DEL:  P_n^T \[D2 L_d(q_{n-1}, q_n) + D1 L_d(q_n, q_{n+1})\] + dt/2 (tau_{n-1} + tau_n) = 0,
//! - right momentum  pi_n = P_n^T D2 L_d(q_{n-1}, q_n) + dt/2 tau_{n-1},
//! - left momentum   pi_n = - P_n^T D1 L_d(q_n, q_{n+1}) - dt/2 tau_n.
//!
//! Joint springs V_s(u) = 1/2 (u - u_r)^T K (u - u_r) enter the reduced discrete Lagrangian
//! at the midpoint, - dt V_s((u_a + u_b)/2); dampers - C udot as discrete forces
//! f^- = f^+ = - C (u_b - u_a)/2.
use super::nodal::{third_derivative_contracted, NodalKinematics};
use super::system::MultibodySystem;
use nalgebra::{DMatrix, DVector};

/// One reduced discrete quantity e_n (d values), as coefficients on the neighbouring
/// nodes n + z (z = -1, 0, +1) and intervals.
#[derive(Clone, Debug, PartialEq)]
pub struct ReducedTerm {
    /// (z, alpha_z): coefficient of M q_{n+z}.
    pub mass: Vec<(isize, f64)>,
    /// beta: coefficient of grad V.
    pub gravity: f64,
    /// (z, kappa_z): coefficient of K u_{n+z}.
    pub spring: Vec<(isize, f64)>,
    /// Coefficient of K u_rest.
    pub spring_rest: f64,
    /// (z, c_z): coefficient of C u_{n+z}.
    pub damper: Vec<(isize, f64)>,
    /// (z, b_z): coefficient of tau_{n+z} (the interval from node n+z to n+z+1).
    pub torque: Vec<(isize, f64)>,
}

impl ReducedTerm {
    /// The reduced DEL at an interior node n:
    /// P_n^T \[ -M (q_{n+1} - 2 q_n + q_{n-1})/dt - dt grad V \]
    /// - dt/2 K ((u_{n-1} + 2 u_n + u_{n+1})/2 - 2 u_r) - C (u_{n+1} - u_{n-1})/2
    /// + dt/2 (tau_{n-1} + tau_n).
    pub fn discrete_euler_lagrange(dt: f64) -> Self {
        ReducedTerm {
            mass: vec![(-1, -1.0 / dt), (0, 2.0 / dt), (1, -1.0 / dt)],
            gravity: -dt,
            spring: vec![(-1, -dt / 4.0), (0, -dt / 2.0), (1, -dt / 4.0)],
            spring_rest: dt,
            damper: vec![(-1, 0.5), (1, -0.5)],
            torque: vec![(-1, dt / 2.0), (0, dt / 2.0)],
        }
    }

    /// The right discrete momentum at node n >= 1:
    /// pi_n = P_n^T \[ M (q_n - q_{n-1})/dt - dt/2 grad V \] - dt/2 K((u_{n-1} + u_n)/2 - u_r)
    /// - C (u_n - u_{n-1})/2 + dt/2 tau_{n-1}.
    pub fn right_momentum(dt: f64) -> Self {
        ReducedTerm {
            mass: vec![(-1, -1.0 / dt), (0, 1.0 / dt)],
            gravity: -dt / 2.0,
            spring: vec![(-1, -dt / 4.0), (0, -dt / 4.0)],
            spring_rest: dt / 2.0,
            damper: vec![(-1, 0.5), (0, -0.5)],
            torque: vec![(-1, dt / 2.0)],
        }
    }

    /// The left discrete momentum at node n <= N-1:
    /// pi_n = P_n^T \[ M (q_{n+1} - q_n)/dt + dt/2 grad V \] + dt/2 K((u_n + u_{n+1})/2 - u_r)
    /// + C (u_{n+1} - u_n)/2 - dt/2 tau_n.
    pub fn left_momentum(dt: f64) -> Self {
        ReducedTerm {
            mass: vec![(0, -1.0 / dt), (1, 1.0 / dt)],
            gravity: dt / 2.0,
            spring: vec![(0, dt / 4.0), (1, dt / 4.0)],
            spring_rest: -dt / 2.0,
            damper: vec![(0, -0.5), (1, 0.5)],
            torque: vec![(0, -dt / 2.0)],
        }
    }

    /// The node offsets z this term depends on through u, sorted.
    pub fn node_offsets(&self) -> Vec<isize> {
        let mut z: Vec<isize> = self
            .mass
            .iter()
            .chain(&self.spring)
            .chain(&self.damper)
            .map(|&(z, _)| z)
            .collect();
        z.sort_unstable();
        z.dedup();
        z
    }
}

/// What a [`ReducedTerm`] needs of a system: M, grad V, springs.
#[derive(Clone, Debug)]
pub struct ReducedDynamics {
    /// Diagonal of M.
    pub mass: DVector<f64>,
    /// grad V (constant).
    pub potential_gradient: DVector<f64>,
    /// Diagonal stiffness K (zeros without springs).
    pub stiffness: DVector<f64>,
    /// Diagonal damping C (zeros without dampers).
    pub damping: DVector<f64>,
    /// Rest angles u_r.
    pub rest: DVector<f64>,
}

/// The nodes n-1, n, n+1 and intervals n-1, n around node n that a [`ReducedTerm`] reads.
#[derive(Clone, Copy, Debug, Default)]
pub struct Neighbourhood<'a> {
    /// Nodal kinematics at n-1, n, n+1 (None where the term does not need them).
    pub nodes: [Option<&'a NodalKinematics>; 3],
    /// u at n-1, n, n+1.
    pub u: [Option<&'a [f64]>; 3],
    /// tau on the intervals n-1 and n.
    pub tau: [Option<&'a [f64]>; 2],
}

impl<'a> Neighbourhood<'a> {
    /// Kinematics at node n+z.
    pub fn node(&self, z: isize) -> &'a NodalKinematics {
        self.nodes[(z + 1) as usize].expect("the term reads this node")
    }

    /// u_{n+z}.
    pub fn u(&self, z: isize) -> &'a [f64] {
        self.u[(z + 1) as usize].expect("the term reads this node")
    }

    /// tau_{n+z}.
    pub fn tau(&self, z: isize) -> &'a [f64] {
        self.tau[(z + 1) as usize].expect("the term reads this interval")
    }
}

/// Value and local first derivatives of a [`ReducedTerm`] at a node.
#[derive(Clone, Debug)]
pub struct TermDerivatives {
    /// e_n (d).
    pub value: DVector<f64>,
    /// (z, de_n/du_{n+z}) (d x d each), for the term's node offsets.
    pub du: Vec<(isize, DMatrix<f64>)>,
    /// (z, b_z): de_n/dtau_{n+z} = b_z I.
    pub dtau: Vec<(isize, f64)>,
}

impl ReducedDynamics {
    /// M, grad V and the springs of `system`.
    pub fn new(system: &MultibodySystem) -> Self {
        let d = system.dofs();
        let (stiffness, damping, rest) = match system.springs() {
            Some(s) => (
                DVector::from_vec(s.stiffness.clone()),
                DVector::from_vec(s.damping.clone()),
                DVector::from_vec(s.rest.clone()),
            ),
            None => (DVector::zeros(d), DVector::zeros(d), DVector::zeros(d)),
        };
        ReducedDynamics {
            mass: DVector::from_vec(system.mass_diagonal()),
            potential_gradient: DVector::from_vec(system.potential_gradient()),
            stiffness,
            damping,
            rest,
        }
    }

    /// y = sum_z alpha_z M q_{n+z} + beta grad V.
    fn bracket(&self, term: &ReducedTerm, at: &Neighbourhood) -> DVector<f64> {
        let mut y = &self.potential_gradient * term.gravity;
        for &(z, alpha) in &term.mass {
            y += at.node(z).q.component_mul(&self.mass) * alpha;
        }
        y
    }

    /// e_n only (what [`ReducedDynamics::evaluate`] gives as `value`, without the
    /// derivatives).
    pub fn value(&self, term: &ReducedTerm, at: &Neighbourhood) -> DVector<f64> {
        let y = self.bracket(term, at);
        self.value_with(term, at, &y)
    }

    /// e_n from the bracket y.
    fn value_with(&self, term: &ReducedTerm, at: &Neighbourhood, y: &DVector<f64>) -> DVector<f64> {
        let mut value = at.node(0).jacobian.tr_mul(y);
        for &(z, kappa) in &term.spring {
            value += DVector::from_column_slice(at.u(z)).component_mul(&self.stiffness) * kappa;
        }
        value += self.rest.component_mul(&self.stiffness) * term.spring_rest;
        for &(z, c) in &term.damper {
            value += DVector::from_column_slice(at.u(z)).component_mul(&self.damping) * c;
        }
        for &(z, b) in &term.torque {
            value += DVector::from_column_slice(at.tau(z)) * b;
        }
        value
    }

    /// e_n and its derivatives with respect to u_{n+z} and tau_{n+z}.
    ///
    /// de/du_n = D^2F_n\[y\] + alpha_0 P_n^T M P_n (+ kappa_0 K + c_0 C),
    /// de/du_{n+z} = alpha_z P_n^T M P_{n+z} (+ kappa_z K + c_z C), de/dtau_{n+z} = b_z I.
    pub fn evaluate(&self, term: &ReducedTerm, at: &Neighbourhood) -> TermDerivatives {
        let own = at.node(0);
        let y = self.bracket(term, at);
        let value = self.value_with(term, at, &y);
        let mut du = Vec::new();
        for z in term.node_offsets() {
            let mut block = if z == 0 {
                own.hessian_contracted(&y)
            } else {
                DMatrix::zeros(own.dofs(), own.dofs())
            };
            for &(zz, alpha) in &term.mass {
                if zz == z {
                    block += own.mass_product(at.node(z), &self.mass) * alpha;
                }
            }
            for &(zz, kappa) in &term.spring {
                if zz == z {
                    block += DMatrix::from_diagonal(&self.stiffness) * kappa;
                }
            }
            for &(zz, c) in &term.damper {
                if zz == z {
                    block += DMatrix::from_diagonal(&self.damping) * c;
                }
            }
            du.push((z, block));
        }
        TermDerivatives {
            value,
            du,
            dtau: term.torque.clone(),
        }
    }

    /// The Hessian of mu . e_n with respect to (u_{n+z1}, u_{n+z2}), as blocks
    /// ((z1, z2), d x d) with z1 <= z2 (the block (z2, z1) is the transpose). With
    /// s = P_n mu, Ds = D(P_n mu) and y as in [`ReducedDynamics::evaluate`]:
    /// - (0, 0): D^3F_n\[mu\]\[y\] + alpha_0 (Ds^T M P_n + P_n^T M Ds) + alpha_0 D^2F_n\[M s\];
    /// - (0, z) and (z, 0): alpha_z Ds^T M P_{n+z};
    /// - (z, z): alpha_z D^2F_{n+z}\[M s\]; other blocks vanish (the spring, damper and
    ///   torque terms are linear).
    pub fn hessian(
        &self,
        system: &MultibodySystem,
        term: &ReducedTerm,
        at: &Neighbourhood,
        mu: &DVector<f64>,
    ) -> Vec<((isize, isize), DMatrix<f64>)> {
        let own = at.node(0);
        let y = self.bracket(term, at);
        let s = &own.jacobian * mu;
        let ms = s.component_mul(&self.mass);
        let mut blocks = Vec::new();
        let mut centre = third_derivative_contracted(system, at.u(0), mu, &y);
        for &(z, alpha) in &term.mass {
            if z == 0 {
                let cross = own.hessian_times_mass_product(mu, own, &self.mass);
                centre +=
                    (&cross + cross.transpose()) * alpha + own.hessian_contracted(&ms) * alpha;
            }
        }
        blocks.push(((0, 0), centre));
        for &(z, alpha) in &term.mass {
            if z == 0 {
                continue;
            }
            // rows: u_n, cols: u_{n+z}
            let mixed = own.hessian_times_mass_product(mu, at.node(z), &self.mass) * alpha;
            if z < 0 {
                blocks.push(((z, 0), mixed.transpose()));
            } else {
                blocks.push(((0, z), mixed));
            }
            blocks.push(((z, z), at.node(z).hessian_contracted(&ms) * alpha));
        }
        blocks
    }
}
