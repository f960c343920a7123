//! What a user-defined term reads at node n: the joint coordinates u_{n+o} and torques
//! tau_{n+o} of its stencil, the time t_n, and body points x(F(u_{n+o})) computed from them
//! by the mechanics, all in one generic scalar type.
use crate::mechanics::kinematics::body_point;
use crate::mechanics::scalar::Real;
use crate::mechanics::{BodyPoint, MultibodySystem};
use crate::ocp::variables::Var;
use nalgebra::Vector3;
use std::cell::OnceCell;
use std::ops::RangeInclusive;

/// The offsets o of the values u_{n+o} and tau_{n+o} that a term reads at node n.
///
/// The default reads u_n only. The term is defined at the nodes n where every value it
/// reads exists: u_{n+o} for 0 <= n + o <= N, tau_{n+o} for 0 <= n + o <= N - 1. Its
/// local variables, and so its gradient entries and Hessian block, are exactly the values
/// it declares.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Reads {
    /// Offsets of the joint coordinates (None: no u; `Some(0..=0)`: u_n; `Some(-1..=1)`:
    /// u_{n-1}, u_n, u_{n+1}).
    pub u: Option<RangeInclusive<isize>>,
    /// Offsets of the torques (None: no torque; `Some(0..=0)`: tau_n).
    pub tau: Option<RangeInclusive<isize>>,
}

impl Default for Reads {
    fn default() -> Self {
        Reads::node()
    }
}

impl Reads {
    /// u_n only.
    pub fn node() -> Self {
        Reads {
            u: Some(0..=0),
            tau: None,
        }
    }

    /// u_n and tau_n.
    pub fn node_and_torque() -> Self {
        Reads {
            u: Some(0..=0),
            tau: Some(0..=0),
        }
    }

    /// tau_n only.
    pub fn torque() -> Self {
        Reads {
            u: None,
            tau: Some(0..=0),
        }
    }

    /// The u offsets (none when no u is read).
    fn u_offsets(&self) -> Vec<isize> {
        self.u.clone().map(|r| r.collect()).unwrap_or_default()
    }

    /// The nodes n in 0..=N at which every value read exists (None: at no node).
    pub fn defined_nodes(&self, intervals: usize) -> Option<RangeInclusive<usize>> {
        let n = intervals as isize;
        let (mut lo, mut hi) = (0, n);
        if let Some(u) = &self.u {
            lo = lo.max(-u.start());
            hi = hi.min(n - u.end());
        }
        if let Some(t) = &self.tau {
            lo = lo.max(-t.start());
            hi = hi.min(n - 1 - t.end());
        }
        (lo <= hi).then_some(lo as usize..=hi as usize)
    }

    /// Whether the offsets are well formed (each range non-empty).
    pub fn check(&self) -> Result<(), String> {
        if self.u.as_ref().is_some_and(|u| u.is_empty())
            || self.tau.as_ref().is_some_and(|t| t.is_empty())
        {
            return Err(format!(
                "reads u offsets {:?} and torque offsets {:?}: every range must be non-empty (start <= end)",
                self.u, self.tau
            ));
        }
        if self.u.is_none() && self.tau.is_none() {
            return Err("reads neither u nor tau (declare the offsets in `reads`)".into());
        }
        Ok(())
    }

    /// The local variables at node n, in the order the AD seeds them: u_{n+o} for every u
    /// offset, d entries each, then tau_{n+o} for every torque offset.
    pub fn variables(&self, node: usize, dofs: usize) -> Vec<Var> {
        let mut vars = Vec::new();
        for o in self.u_offsets() {
            let m = (node as isize + o) as usize;
            vars.extend((0..dofs).map(|i| Var::U(m, i)));
        }
        if let Some(t) = &self.tau {
            for o in t.clone() {
                let m = (node as isize + o) as usize;
                vars.extend((0..dofs).map(|i| Var::Tau(m, i)));
            }
        }
        vars
    }
}

/// The values of one node's local variables in the scalar type `D` (f64, or a dual
/// number carrying derivatives), as a term reads them.
pub struct NodeValues<'a, D: Real> {
    system: &'a MultibodySystem,
    /// The node index n.
    pub node: usize,
    /// The number of intervals N.
    pub intervals: usize,
    /// The node's time t_n = n dt \[s\].
    pub time: f64,
    /// The time step dt \[s\].
    pub dt: f64,
    reads: &'a Reads,
    u: Vec<&'a [D]>,
    tau: Vec<&'a [D]>,
    q: Vec<OnceCell<Vec<D>>>,
}

impl<'a, D: Real> NodeValues<'a, D> {
    /// Splits the local variables `x` (ordered as [`Reads::variables`]) into the values.
    pub(crate) fn new(
        system: &'a MultibodySystem,
        node: usize,
        intervals: usize,
        dt: f64,
        reads: &'a Reads,
        x: &'a [D],
    ) -> Self {
        let d = system.dofs();
        let nu = reads.u_offsets().len();
        let u: Vec<&[D]> = x[..nu * d].chunks(d.max(1)).collect();
        let tau: Vec<&[D]> = x[nu * d..].chunks(d.max(1)).collect();
        NodeValues {
            system,
            node,
            intervals,
            time: node as f64 * dt,
            dt,
            reads,
            u,
            tau,
            q: (0..nu).map(|_| OnceCell::new()).collect(),
        }
    }

    /// The system.
    pub fn system(&self) -> &MultibodySystem {
        self.system
    }

    fn u_slot(&self, offset: isize) -> usize {
        let offsets = self.reads.u_offsets();
        offsets
            .iter()
            .position(|&o| o == offset)
            .unwrap_or_else(|| {
                panic!(
                    "a custom term reads u_(n{offset:+}) but declares the u offsets {:?} (fix its `reads`)",
                    self.reads.u
                )
            })
    }

    /// u_n: the node's joint coordinates \[rad or m\].
    pub fn u(&self) -> &[D] {
        self.u_at(0)
    }

    /// u_{n+offset}.
    ///
    /// # Panics
    /// When `offset` lies outside the term's declared [`Reads::u`].
    pub fn u_at(&self, offset: isize) -> &[D] {
        self.u[self.u_slot(offset)]
    }

    /// tau_n: the node's joint torques \[N m or N\].
    pub fn tau(&self) -> &[D] {
        self.tau_at(0)
    }

    /// tau_{n+offset}.
    ///
    /// # Panics
    /// When the term declares no torque offsets or `offset` lies outside them.
    pub fn tau_at(&self, offset: isize) -> &[D] {
        let range = self.reads.tau.as_ref();
        assert!(
            range.is_some_and(|r| r.contains(&offset)),
            "a custom term reads tau_(n{offset:+}) but declares the torque offsets {range:?} (fix its `reads`)"
        );
        let start = *range.expect("checked above").start();
        self.tau[(offset - start) as usize]
    }

    /// q_{n+offset} = F(u_{n+offset}): the director coordinates of every body (computed
    /// once per evaluation).
    ///
    /// # Panics
    /// When `offset` lies outside the term's declared [`Reads::u`].
    pub fn configuration_at(&self, offset: isize) -> &[D] {
        let slot = self.u_slot(offset);
        self.q[slot].get_or_init(|| {
            let mut q = vec![D::from(0.0); self.system.coordinates()];
            self.system.configuration(self.u[slot], &mut q);
            q
        })
    }

    /// x(q_n): the position of a body point at node n \[m\].
    pub fn point(&self, point: &BodyPoint) -> Vector3<D> {
        self.point_at(0, point)
    }

    /// x(q_{n+offset}): the position of a body point at node n + offset \[m\].
    pub fn point_at(&self, offset: isize, point: &BodyPoint) -> Vector3<D> {
        body_point(
            self.configuration_at(offset),
            point.body,
            &point.coordinates,
        )
    }
}
