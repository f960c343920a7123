//! The holonomic constraints g(q) = 0 as constant quadratic forms, one row at a time.
//!
//! Every row of g touches one body (its six internal constraints) or the two bodies of a
//! joint, and is a polynomial of degree two in their coordinates, so
//!
//!   g_r(q) = g_r(0) + l_r . q + 1/2 q^T H_r q,    G_r(q) = dg_r/dq = l_r + H_r q,
//!
//! with l_r and H_r constant and non-zero on at most 24 coordinates. They are read off once
//! at q = 0 by dual and hyper-dual numbers that seed, in one evaluation of g, the same
//! coordinate of every body of one depth parity (a row never touches two bodies of equal
//! parity: a body and its parent): 24 + 300 evaluations of g, whatever the number of
//! bodies, so time and memory stay linear in the bodies.
use crate::mechanics::{JointKind, MultibodySystem};
use num_dual::{Dual64, HyperDual64};

const BODY: usize = crate::mechanics::body::BODY_COORDINATES;

/// One row r of g: the coordinates it touches, l_r and H_r on them.
#[derive(Clone, Debug, Default)]
pub struct RowForm {
    /// The coordinates of q on which G_r can be non-zero, increasing.
    pub coords: Vec<usize>,
    /// l_r on `coords`.
    pub linear: Vec<f64>,
    /// H_r as (i, j, value) over positions in `coords`, every non-zero entry (both (i, j)
    /// and (j, i)).
    pub hessian: Vec<(usize, usize, f64)>,
}

impl RowForm {
    /// G_r(q) on `coords`: l_r + H_r q, written into `out` (length `coords.len()`).
    pub fn gradient(&self, q: &[f64], out: &mut [f64]) {
        out.copy_from_slice(&self.linear);
        for &(i, j, v) in &self.hessian {
            out[i] += v * q[self.coords[j]];
        }
    }
}

/// l_r and H_r of every row of g.
#[derive(Clone, Debug, Default)]
pub struct ConstraintForms {
    /// One form per row of g, in the order of [`MultibodySystem::constraints`].
    pub rows: Vec<RowForm>,
}

/// The bodies each row of g touches, in the order of [`MultibodySystem::constraints`]:
/// six internal rows per body, then every joint's rows (its child and its parent).
pub fn row_bodies(system: &MultibodySystem) -> Vec<Vec<usize>> {
    let mut rows = Vec::with_capacity(system.constraint_count());
    for k in 0..system.bodies().len() {
        rows.extend(std::iter::repeat_n(vec![k], 6));
    }
    for joint in system.joints() {
        if matches!(joint.kind, JointKind::Free) {
            continue;
        }
        let mut bodies = vec![joint.child];
        bodies.extend(joint.parent);
        rows.extend(std::iter::repeat_n(bodies, joint.kind.constraints()));
    }
    debug_assert_eq!(rows.len(), system.constraint_count());
    rows
}

/// The depth parity of every body (0 on the base's children).
pub fn parities(system: &MultibodySystem) -> Vec<usize> {
    let mut parity = vec![0; system.bodies().len()];
    for &b in system.topological_order() {
        let joint = &system.joints()[system.joint_of_body(b)];
        parity[b] = joint.parent.map_or(0, |p| 1 - parity[p]);
    }
    parity
}

impl ConstraintForms {
    /// Reads l_r and H_r off g at q = 0.
    pub fn new(system: &MultibodySystem) -> Self {
        let (nq, m) = (system.coordinates(), system.constraint_count());
        let bodies = row_bodies(system);
        let parity = parities(system);
        // The body of row r with parity c, if the row touches one.
        let body_of = |r: usize, c: usize| bodies[r].iter().copied().find(|&b| parity[b] == c);
        let by_parity: [Vec<usize>; 2] = [0, 1].map(|c| {
            (0..system.bodies().len())
                .filter(|&b| parity[b] == c)
                .collect()
        });
        let seed = |c: usize, a: usize| by_parity[c].iter().map(move |&b| BODY * b + a);
        // Dense per-row accumulators over the row's bodies' 12 or 24 coordinates.
        let local = |r: usize, b: usize, a: usize| -> usize {
            let slot = bodies[r].iter().position(|&x| x == b).expect("row body");
            BODY * slot + a
        };
        let mut linear: Vec<Vec<f64>> = bodies.iter().map(|b| vec![0.0; BODY * b.len()]).collect();
        let mut second: Vec<Vec<f64>> = bodies
            .iter()
            .map(|b| vec![0.0; (BODY * b.len()).pow(2)])
            .collect();
        let mut qd = vec![Dual64::from(0.0); nq];
        let mut gd = vec![Dual64::from(0.0); m];
        for c in 0..2 {
            for a in 0..BODY {
                seed(c, a).for_each(|i| qd[i].eps = 1.0);
                system.constraints(&qd, &mut gd);
                seed(c, a).for_each(|i| qd[i].eps = 0.0);
                for r in 0..m {
                    if let Some(b) = body_of(r, c) {
                        linear[r][local(r, b, a)] = gd[r].eps;
                    }
                }
            }
        }
        let mut qh = vec![HyperDual64::from(0.0); nq];
        let mut gh = vec![HyperDual64::from(0.0); m];
        for c1 in 0..2 {
            for a1 in 0..BODY {
                for c2 in c1..2 {
                    let first = if c2 == c1 { a1 } else { 0 };
                    for a2 in first..BODY {
                        seed(c1, a1).for_each(|i| qh[i].eps1 = 1.0);
                        seed(c2, a2).for_each(|i| qh[i].eps2 = 1.0);
                        system.constraints(&qh, &mut gh);
                        seed(c1, a1).for_each(|i| qh[i].eps1 = 0.0);
                        seed(c2, a2).for_each(|i| qh[i].eps2 = 0.0);
                        for r in 0..m {
                            let v = gh[r].eps1eps2;
                            if v == 0.0 {
                                continue;
                            }
                            let (Some(b1), Some(b2)) = (body_of(r, c1), body_of(r, c2)) else {
                                continue;
                            };
                            let (i, j) = (local(r, b1, a1), local(r, b2, a2));
                            let w = BODY * bodies[r].len();
                            second[r][i * w + j] = v;
                            second[r][j * w + i] = v;
                        }
                    }
                }
            }
        }
        let rows = (0..m)
            .map(|r| Self::compress(&bodies[r], &linear[r], &second[r]))
            .collect();
        ConstraintForms { rows }
    }

    /// The row's form on the coordinates where l_r or H_r is non-zero.
    fn compress(bodies: &[usize], linear: &[f64], second: &[f64]) -> RowForm {
        let w = linear.len();
        let global = |i: usize| BODY * bodies[i / BODY] + i % BODY;
        let mut keep: Vec<usize> = (0..w)
            .filter(|&i| linear[i] != 0.0 || (0..w).any(|j| second[i * w + j] != 0.0))
            .collect();
        keep.sort_by_key(|&i| global(i));
        let pos = |i: usize| keep.iter().position(|&k| k == i);
        let mut hessian = Vec::new();
        for (pi, &i) in keep.iter().enumerate() {
            for j in 0..w {
                let v = second[i * w + j];
                if v != 0.0 {
                    hessian.push((pi, pos(j).expect("kept column"), v));
                }
            }
        }
        RowForm {
            coords: keep.iter().map(|&i| global(i)).collect(),
            linear: keep.iter().map(|&i| linear[i]).collect(),
            hessian,
        }
    }
}
