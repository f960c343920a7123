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
use super::nodal::NodalKinematics;
use super::system::MultibodySystem;
use super::tree_derivatives::zeroed;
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

    /// The node offsets z this term depends on through u, sorted (a subset of -1, 0, 1).
    pub fn node_offsets(&self) -> impl Iterator<Item = isize> + '_ {
        (-1..=1).filter(move |z| {
            self.mass
                .iter()
                .chain(&self.spring)
                .chain(&self.damper)
                .any(|&(zz, _)| zz == *z)
        })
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

/// Storage of [`ReducedDynamics::hessian_into`]: s = P mu, M s and two d x d products.
#[derive(Default)]
struct HessianScratch {
    s: DVector<f64>,
    ms: DVector<f64>,
    cross: DMatrix<f64>,
    hc: DMatrix<f64>,
}

thread_local! {
    static HESSIAN_SCRATCH: std::cell::RefCell<HessianScratch> = std::cell::RefCell::default();
    /// The bracket y of the allocation-free evaluations, one per thread.
    static BRACKET: std::cell::RefCell<DVector<f64>> = std::cell::RefCell::new(DVector::zeros(0));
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

    /// e_n only (what [`ReducedDynamics::evaluate`] gives as `value`, without the
    /// derivatives).
    pub fn value(&self, term: &ReducedTerm, at: &Neighbourhood) -> DVector<f64> {
        let mut out = DVector::zeros(at.node(0).dofs());
        self.value_into(term, at, out.as_mut_slice());
        out
    }

    /// e_n written into `out` (d values), allocation-free after the first call on a
    /// thread: e = P_n^T y + the linear terms, y = beta grad V + sum_z alpha_z M q_{n+z} in
    /// a per-thread buffer.
    pub fn value_into(&self, term: &ReducedTerm, at: &Neighbourhood, out: &mut [f64]) {
        BRACKET.with_borrow_mut(|y| {
            self.bracket_into(term, at, y);
            let own = at.node(0);
            for (i, e) in out.iter_mut().enumerate() {
                let mut v = own.jacobian.column(i).dot(y);
                for &(z, kappa) in &term.spring {
                    v += at.u(z)[i] * self.stiffness[i] * kappa;
                }
                v += self.rest[i] * self.stiffness[i] * term.spring_rest;
                for &(z, c) in &term.damper {
                    v += at.u(z)[i] * self.damping[i] * c;
                }
                for &(z, b) in &term.torque {
                    v += at.tau(z)[i] * b;
                }
                *e = v;
            }
        });
    }

    /// y = sum_z alpha_z M q_{n+z} + beta grad V, into `y` (resized to n when needed).
    fn bracket_into(&self, term: &ReducedTerm, at: &Neighbourhood, y: &mut DVector<f64>) {
        let (mass, grad_v) = (self.mass.as_slice(), self.potential_gradient.as_slice());
        if y.len() != mass.len() {
            *y = DVector::zeros(mass.len());
        }
        let y = y.as_mut_slice();
        for (yc, g) in y.iter_mut().zip(grad_v) {
            *yc = g * term.gravity;
        }
        for &(z, alpha) in &term.mass {
            let q = at.node(z).q.as_slice();
            debug_assert_eq!(q.len(), mass.len());
            for ((yc, qc), mc) in y.iter_mut().zip(q).zip(mass) {
                *yc += qc * mc * alpha;
            }
        }
    }

    /// e_n and its derivatives with respect to u_{n+z} and tau_{n+z}.
    ///
    /// de/du_n = D^2F_n\[y\] + alpha_0 P_n^T M P_n (+ kappa_0 K + c_0 C),
    /// de/du_{n+z} = alpha_z P_n^T M P_{n+z} (+ kappa_z K + c_z C), de/dtau_{n+z} = b_z I.
    pub fn evaluate(&self, term: &ReducedTerm, at: &Neighbourhood) -> TermDerivatives {
        let value = self.value(term, at);
        let mut blocks: [DMatrix<f64>; 3] = std::array::from_fn(|_| DMatrix::zeros(0, 0));
        self.du_blocks_into(term, at, &mut blocks);
        let du = term
            .node_offsets()
            .map(|z| (z, std::mem::take(&mut blocks[(z + 1) as usize])))
            .collect();
        TermDerivatives {
            value,
            du,
            dtau: term.torque.clone(),
        }
    }

    /// The blocks de_n/du_{n+z} of [`ReducedDynamics::evaluate`] written into
    /// `blocks[z + 1]` for the term's offsets z (each resized to d x d),
    /// allocation-free after the first call on a thread for trees of revolute, universal
    /// and fixed joints. The torque derivatives are the term's `torque` coefficients.
    pub fn du_blocks_into(
        &self,
        term: &ReducedTerm,
        at: &Neighbourhood,
        blocks: &mut [DMatrix<f64>; 3],
    ) {
        let own = at.node(0);
        let d = own.dofs();
        BRACKET.with_borrow_mut(|y| {
            self.bracket_into(term, at, y);
            for z in term.node_offsets() {
                let block = &mut blocks[(z + 1) as usize];
                if z == 0 {
                    own.hessian_contracted_into(y, block);
                } else {
                    zeroed(block, d);
                }
                for &(zz, alpha) in &term.mass {
                    if zz == z {
                        own.mass_product_add(at.node(z), &self.mass, alpha, block);
                    }
                }
                for &(zz, kappa) in &term.spring {
                    if zz == z {
                        for i in 0..d {
                            block[(i, i)] += self.stiffness[i] * kappa;
                        }
                    }
                }
                for &(zz, c) in &term.damper {
                    if zz == z {
                        for i in 0..d {
                            block[(i, i)] += self.damping[i] * c;
                        }
                    }
                }
            }
        });
    }

    /// The blocks of [`ReducedDynamics::hessian`] written into `out[..k]` (k returned;
    /// entries beyond k keep their storage for the next call): allocation-free after the
    /// first call on a thread for trees of revolute, universal and fixed joints.
    pub fn hessian_into(
        &self,
        system: &MultibodySystem,
        term: &ReducedTerm,
        at: &Neighbourhood,
        mu: &DVector<f64>,
        out: &mut Vec<((isize, isize), DMatrix<f64>)>,
    ) -> usize {
        let own = at.node(0);
        let d = own.dofs();
        // Slot 0 is the centre (0, 0); the k-th neighbour term of term.mass has its mixed
        // block in slot 1 + 2k and its diagonal block (z, z) in slot 2 + 2k.
        let neighbours = term.mass.iter().filter(|m| m.0 != 0).map(|m| m.0);
        let keys = std::iter::once((0, 0))
            .chain(neighbours.flat_map(|z| [if z < 0 { (z, 0) } else { (0, z) }, (z, z)]));
        let mut used = 0;
        for key in keys {
            if out.len() == used {
                out.push((key, DMatrix::zeros(d, d)));
            }
            if out[used].1.shape() != (d, d) {
                out[used].1 = DMatrix::zeros(d, d);
            }
            out[used].0 = key;
            used += 1;
        }
        let centre = 0;
        BRACKET.with_borrow_mut(|y| {
            HESSIAN_SCRATCH.with_borrow_mut(|scratch| {
                let HessianScratch { s, ms, cross, hc } = scratch;
                self.bracket_into(term, at, y);
                if s.len() != own.q.len() {
                    *s = DVector::zeros(own.q.len());
                    *ms = DVector::zeros(own.q.len());
                }
                s.gemv(1.0, &own.jacobian, mu, 0.0);
                ms.copy_from(s);
                ms.component_mul_assign(&self.mass);
                own.third_contracted_into(system, at.u(0), mu, y, &mut out[centre].1);
                for &(z, alpha) in &term.mass {
                    if z == 0 {
                        own.hessian_times_mass_product_into(mu, own, &self.mass, cross);
                        own.hessian_contracted_into(ms, hc);
                        let block = &mut out[centre].1;
                        for a in 0..d {
                            for b in 0..d {
                                block[(a, b)] +=
                                    (cross[(a, b)] + cross[(b, a)]) * alpha + hc[(a, b)] * alpha;
                            }
                        }
                    }
                }
                let mut k = 0;
                for &(z, alpha) in &term.mass {
                    if z == 0 {
                        continue;
                    }
                    let (mixed, diagonal) = (1 + 2 * k, 2 + 2 * k);
                    own.hessian_times_mass_product_into(mu, at.node(z), &self.mass, cross);
                    let block = &mut out[mixed].1;
                    for a in 0..d {
                        for b in 0..d {
                            // rows: u_n, cols: u_{n+z}; stored transposed for z < 0.
                            let v = cross[(a, b)] * alpha;
                            if z < 0 {
                                block[(b, a)] = v;
                            } else {
                                block[(a, b)] = v;
                            }
                        }
                    }
                    at.node(z).hessian_contracted_into(ms, hc);
                    let block = &mut out[diagonal].1;
                    for a in 0..d {
                        for b in 0..d {
                            block[(a, b)] = hc[(a, b)] * alpha;
                        }
                    }
                    k += 1;
                }
            })
        });
        used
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
        let mut blocks = Vec::new();
        let k = self.hessian_into(system, term, at, mu, &mut blocks);
        blocks.truncate(k);
        blocks
    }
}
