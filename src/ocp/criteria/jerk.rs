//! Minimum jerk: squared third differences of a signal x_n, J = dt sum_n |j_n|^2 with
//! j_n = (x_{n+3} - 3 x_{n+2} + 3 x_{n+1} - x_n)/dt^3.
//!
//! - [`MinJerk::with_rest_nodes`] (`min_jerk`): x_n the fingertip, n = -2..N-1 with the rest
//!   nodes x_{-2} = x_{-1} = x_0 and x_{N+1} = x_{N+2} = x_N: the tip rests before t_0
//!   and after t_N (Flash and Hogan's boundary conditions), so the optimum is unique.
//! - [`MinJerk::interior`] (`min_jerk_interior`): the paper's sum over interior third
//!   differences n = 0..N-3 only. Degenerate: every tip path quadratic in time has zero
//!   jerk, so the minimum 0 is attained by a whole family and Ipopt need not converge.
//! - [`MinAngularJerk`] (`min_angular_jerk`): x_n = u_n, the joint-space jerk of Friedman
//!   and Flash (2009), with the same rest nodes.
//!
//! With x_n linear in q (a body point) or equal to u_n, dj_n/du_m = c_{nm} Dx_m and the
//! Hessian is exactly 2 dt sum_n [ (sum_m c_{nm} Dx_m)^T (sum_m c_{nm} Dx_m)
//! + sum_m c_{nm} D^2x_m\[j_n\] ].
use super::{Context, CostTerm};
use crate::mechanics::{BodyPoint, NodalKinematics};
use crate::ocp::iterate::Iterate;
use crate::ocp::variables::{add_u_block, GradientSink, HessianSink, Var};
use nalgebra::{DMatrix, DVector, Vector3};

/// Cartesian jerk of a body point.
#[derive(Clone, Debug)]
pub struct MinJerk {
    point: BodyPoint,
    rest_nodes: bool,
}

impl MinJerk {
    /// `min_jerk`: with rest nodes before t_0 and after t_N (well posed).
    pub fn with_rest_nodes(point: BodyPoint) -> Self {
        MinJerk {
            point,
            rest_nodes: true,
        }
    }

    /// `min_jerk_interior`: the paper's interior-only sum (degenerate).
    pub fn interior(point: BodyPoint) -> Self {
        MinJerk {
            point,
            rest_nodes: false,
        }
    }
}

/// Joint-space (angular) jerk with rest nodes.
#[derive(Clone, Copy, Debug, Default)]
pub struct MinAngularJerk;

/// What the jerk is taken of.
trait Signal {
    fn value(&self, node: &NodalKinematics, u: &[f64]) -> DVector<f64>;
    fn jacobian(&self, node: &NodalKinematics) -> DMatrix<f64>;
    /// D^2 (w . x)/du^2, or None where x is linear in u.
    fn hessian(&self, node: &NodalKinematics, w: &DVector<f64>) -> Option<DMatrix<f64>>;
}

impl Signal for BodyPoint {
    fn value(&self, node: &NodalKinematics, _u: &[f64]) -> DVector<f64> {
        let x = self.position(node.q.as_slice());
        DVector::from_column_slice(x.as_slice())
    }
    fn jacobian(&self, node: &NodalKinematics) -> DMatrix<f64> {
        BodyPoint::jacobian(self, node)
    }
    fn hessian(&self, node: &NodalKinematics, w: &DVector<f64>) -> Option<DMatrix<f64>> {
        Some(self.hessian_contracted(node, &Vector3::new(w[0], w[1], w[2])))
    }
}

struct JointAngles;

impl Signal for JointAngles {
    fn value(&self, _node: &NodalKinematics, u: &[f64]) -> DVector<f64> {
        DVector::from_column_slice(u)
    }
    fn jacobian(&self, node: &NodalKinematics) -> DMatrix<f64> {
        DMatrix::identity(node.dofs(), node.dofs())
    }
    fn hessian(&self, _node: &NodalKinematics, _w: &DVector<f64>) -> Option<DMatrix<f64>> {
        None
    }
}

/// The third differences: for each j_n, its (node, coefficient) list, nodes clamped to
/// 0..N (rest nodes) and coefficients of equal nodes merged (j_n = sum_m c_m x_m with
/// c = (-1, 3, -3, 1)/dt^3 before merging).
pub fn stencils(intervals: usize, dt: f64, rest_nodes: bool) -> Vec<Vec<(usize, f64)>> {
    let n = intervals as isize;
    let range = if rest_nodes { -2..n } else { 0..n - 2 };
    let c = [-1.0, 3.0, -3.0, 1.0];
    range
        .map(|start| {
            let mut s: Vec<(usize, f64)> = Vec::new();
            for (k, ck) in c.iter().enumerate() {
                let m = (start + k as isize).clamp(0, n) as usize;
                match s.iter_mut().find(|(mm, _)| *mm == m) {
                    Some(e) => e.1 += ck / dt.powi(3),
                    None => s.push((m, ck / dt.powi(3))),
                }
            }
            s.retain(|&(_, c)| c != 0.0);
            s
        })
        .collect()
}

fn jerks(signal: &dyn Signal, it: &Iterate, stencils: &[Vec<(usize, f64)>]) -> Vec<DVector<f64>> {
    let x: Vec<DVector<f64>> = it
        .nodes
        .iter()
        .zip(&it.u)
        .map(|(node, u)| signal.value(node, u))
        .collect();
    stencils
        .iter()
        .map(|s| {
            s.iter()
                .fold(DVector::zeros(x[0].len()), |acc, &(m, c)| acc + &x[m] * c)
        })
        .collect()
}

fn value(signal: &dyn Signal, it: &Iterate, rest: bool) -> f64 {
    let st = stencils(it.intervals(), it.dt, rest);
    it.dt
        * jerks(signal, it, &st)
            .iter()
            .map(|j| j.norm_squared())
            .sum::<f64>()
}

fn gradient(signal: &dyn Signal, it: &Iterate, rest: bool, sink: &mut dyn GradientSink) {
    let st = stencils(it.intervals(), it.dt, rest);
    let js = jerks(signal, it, &st);
    let dx: Vec<DMatrix<f64>> = it.nodes.iter().map(|node| signal.jacobian(node)).collect();
    for (s, j) in st.iter().zip(&js) {
        for &(m, c) in s {
            let g = dx[m].tr_mul(j) * (2.0 * it.dt * c);
            for (i, v) in g.iter().enumerate() {
                sink.add(Var::U(m, i), *v);
            }
        }
    }
}

fn hessian(signal: &dyn Signal, it: &Iterate, rest: bool, sink: &mut dyn HessianSink) {
    let st = stencils(it.intervals(), it.dt, rest);
    let js = jerks(signal, it, &st);
    let dx: Vec<DMatrix<f64>> = it.nodes.iter().map(|node| signal.jacobian(node)).collect();
    let w = 2.0 * it.dt;
    for (s, j) in st.iter().zip(&js) {
        for (a, &(ma, ca)) in s.iter().enumerate() {
            let mut diag = dx[ma].tr_mul(&dx[ma]) * (ca * ca);
            if let Some(h) = signal.hessian(&it.nodes[ma], j) {
                diag += h * ca;
            }
            add_u_block(sink, ma, ma, &diag, w);
            for &(mb, cb) in &s[a + 1..] {
                add_u_block(sink, ma, mb, &(dx[ma].tr_mul(&dx[mb]) * (ca * cb)), w);
            }
        }
    }
}

impl CostTerm for MinJerk {
    /// A sum over nodes of torques, joint coordinates one by one or one body point: no
    /// coupling between branches.
    fn coupling(&self) -> super::TermCoupling {
        super::TermCoupling::RootPaths
    }
    fn rest_jerk_point(&self) -> Option<&BodyPoint> {
        self.rest_nodes.then_some(&self.point)
    }
    fn name(&self) -> String {
        if self.rest_nodes {
            "min_jerk".into()
        } else {
            "min_jerk_interior".into()
        }
    }
    fn value(&self, _ctx: &Context, it: &Iterate) -> f64 {
        value(&self.point, it, self.rest_nodes)
    }
    fn gradient(&self, _ctx: &Context, it: &Iterate, sink: &mut dyn GradientSink) {
        gradient(&self.point, it, self.rest_nodes, sink)
    }
    fn hessian(&self, _ctx: &Context, it: &Iterate, sink: &mut dyn HessianSink) {
        hessian(&self.point, it, self.rest_nodes, sink)
    }
}

impl CostTerm for MinAngularJerk {
    /// A sum over nodes of torques, joint coordinates one by one or one body point: no
    /// coupling between branches.
    fn coupling(&self) -> super::TermCoupling {
        super::TermCoupling::RootPaths
    }
    fn name(&self) -> String {
        "min_angular_jerk".into()
    }
    fn value(&self, _ctx: &Context, it: &Iterate) -> f64 {
        value(&JointAngles, it, true)
    }
    fn gradient(&self, _ctx: &Context, it: &Iterate, sink: &mut dyn GradientSink) {
        gradient(&JointAngles, it, true, sink)
    }
    fn hessian(&self, _ctx: &Context, it: &Iterate, sink: &mut dyn HessianSink) {
        hessian(&JointAngles, it, true, sink)
    }
}

/// The jerk vectors j_n of a body point along a trajectory (rest nodes included), for
/// reports.
pub fn point_jerks(point: &BodyPoint, it: &Iterate) -> Vec<DVector<f64>> {
    jerks(point, it, &stencils(it.intervals(), it.dt, true))
}

#[cfg(test)]
mod tests {
    use super::stencils;

    #[test]
    fn rest_stencils_cover_every_node_and_sum_to_zero() {
        let st = stencils(6, 1.0, true);
        assert_eq!(st.len(), 8);
        assert_eq!(
            st[0],
            vec![(0, -1.0 + 3.0 - 3.0), (1, 1.0)]
                .into_iter()
                .filter(|p| p.1 != 0.0)
                .collect::<Vec<_>>()
        );
        for s in &st {
            assert!(s.iter().map(|p| p.1).sum::<f64>().abs() < 1e-12);
        }
        assert_eq!(stencils(6, 1.0, false).len(), 4);
    }
}
