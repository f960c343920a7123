//! The constraint rows of the multiplier transcription: values, Jacobian and Hessian
//! entries, emitted in a fixed order (see [`super::assembly`]).
use super::{AngleRow, DynamicsRows, MultiplierTranscription};
use crate::ocp::redundant::{revolute_angle, revolute_angle_hessian};
use crate::ocp::rotation_steps;
use num_dual::{Dual64, HyperDual64};

/// Entries (row, column, value); repeated positions add up.
pub(super) type Emit<'a> = &'a mut dyn FnMut(usize, usize, f64);

impl MultiplierTranscription {
    /// c = sum_z b_z tau_{n+z} - pi of a dynamics group: the torque that B(q_n)^T turns
    /// into forces on the directors.
    fn couple(&self, rows: &DynamicsRows, x: &[f64]) -> Vec<f64> {
        let mut c: Vec<f64> = rows.rhs.iter().map(|p| -p).collect();
        for &(z, b) in &rows.term.torque {
            let k = (rows.node as isize + z) as usize;
            for (ci, t) in c.iter_mut().zip(self.tau(x, k)) {
                *ci += b * t;
            }
        }
        c
    }

    /// The coordinates a joint angle depends on: the directors of the joint's child and
    /// parent.
    fn angle_coordinates(&self, joint: usize) -> Vec<usize> {
        let j = &self.problem.system.joints()[joint];
        let mut coords: Vec<usize> = rotation_steps::directors(j.child).collect();
        if let Some(p) = j.parent {
            coords.extend(rotation_steps::directors(p));
        }
        coords
    }

    /// g(x), every row (the angle rows as angles, bounded by the constraint bounds).
    pub(super) fn constraint_values(&self, x: &[f64], g: &mut [f64]) {
        let system = &self.problem.system;
        let (m, nq) = (self.m, self.nq);
        for k in 1..=self.problem.intervals {
            system.constraints(self.q(x, k), &mut g[(k - 1) * m..k * m]);
        }
        let mut grad = [0.0; 24];
        for rows in &self.dynamics_rows {
            let out = &mut g[rows.first_row..rows.first_row + nq];
            out.copy_from_slice(self.dynamics.potential_gradient.as_slice());
            out.iter_mut().for_each(|v| *v *= rows.term.gravity);
            for &(z, alpha) in &rows.term.mass {
                let q = self.q(x, (rows.node as isize + z) as usize);
                for a in 0..nq {
                    out[a] += alpha * self.dynamics.mass[a] * q[a];
                }
            }
            let qn = self.q(x, rows.node);
            let lambda = &x[rows.first_lambda..rows.first_lambda + m];
            for (form, &l) in self.forms.rows.iter().zip(lambda) {
                let gr = &mut grad[..form.coords.len()];
                form.gradient(qn, gr);
                for (&a, &v) in form.coords.iter().zip(gr.iter()) {
                    out[a] += l * v;
                }
            }
            self.torques.add_forces(qn, &self.couple(rows, x), out);
        }
        let qn = self.q(x, self.problem.intervals);
        for t in &self.targets {
            let p = t.point.position(qn);
            for (r, &c) in t.components.iter().enumerate() {
                g[t.first_row + r] = p[c] - t.position[c];
            }
        }
        for ar in &self.angle_rows {
            g[ar.row] = ar
                .terms
                .iter()
                .map(|&(node, sign)| sign * revolute_angle(system, self.q(x, node), ar.joint))
                .sum();
        }
        for rr in &self.rotation_rows {
            g[rr.row] = rotation_steps::trace(self.q(x, rr.node), self.q(x, rr.node + 1), rr.body);
        }
    }

    /// Every Jacobian entry at x, in a fixed order.
    pub(super) fn emit_jacobian(&self, x: &[f64], emit: Emit) {
        let (m, n) = (self.m, self.problem.intervals);
        let mut grad = [0.0; 24];
        for k in 1..=n {
            let q = self.q(x, k);
            for (r, form) in self.forms.rows.iter().enumerate() {
                let gr = &mut grad[..form.coords.len()];
                form.gradient(q, gr);
                for (&a, &v) in form.coords.iter().zip(gr.iter()) {
                    emit((k - 1) * m + r, self.q_index(k, a), v);
                }
            }
        }
        for rows in &self.dynamics_rows {
            self.emit_dynamics_jacobian(rows, x, &mut grad, emit);
        }
        for t in &self.targets {
            let (b, xc) = (t.point.body, t.point.coordinates);
            for (r, &c) in t.components.iter().enumerate() {
                emit(t.first_row + r, self.q_index(n, 12 * b + c), 1.0);
                for i in 0..3 {
                    emit(
                        t.first_row + r,
                        self.q_index(n, 12 * b + 3 * (i + 1) + c),
                        xc[i],
                    );
                }
            }
        }
        self.emit_angle_jacobian(x, emit);
        for rr in &self.rotation_rows {
            for (node, other) in [(rr.node, rr.node + 1), (rr.node + 1, rr.node)] {
                if node == 0 {
                    continue;
                }
                let qo = self.q(x, other);
                for c in rotation_steps::directors(rr.body) {
                    emit(rr.row, self.q_index(node, c), qo[c]);
                }
            }
        }
    }

    /// The Jacobian entries of one dynamics group: mass, constraint forces G^T lambda,
    /// torque couples B^T c.
    fn emit_dynamics_jacobian(
        &self,
        rows: &DynamicsRows,
        x: &[f64],
        grad: &mut [f64; 24],
        emit: Emit,
    ) {
        let (nq, own) = (self.nq, rows.node);
        for &(z, alpha) in &rows.term.mass {
            let k = (own as isize + z) as usize;
            if k == 0 {
                continue;
            }
            for a in 0..nq {
                emit(
                    rows.first_row + a,
                    self.q_index(k, a),
                    alpha * self.dynamics.mass[a],
                );
            }
        }
        let qn = self.q(x, own);
        for (r, form) in self.forms.rows.iter().enumerate() {
            let gr = &mut grad[..form.coords.len()];
            form.gradient(qn, gr);
            for (&a, &v) in form.coords.iter().zip(gr.iter()) {
                emit(rows.first_row + a, rows.first_lambda + r, v);
            }
            if own >= 1 {
                // d(G^T lambda)/dq = sum_r lambda_r H_r.
                let l = x[rows.first_lambda + r];
                for &(i, j, v) in &form.hessian {
                    emit(
                        rows.first_row + form.coords[i],
                        self.q_index(own, form.coords[j]),
                        l * v,
                    );
                }
            }
        }
        let c = self.couple(rows, x);
        let mut dq = |row: usize, col: usize, v: f64| {
            if own >= 1 {
                emit(rows.first_row + row, self.q_index(own, col), v);
            }
        };
        let mut dc_entries = Vec::new();
        self.torques.jacobian(qn, &c, &mut dq, &mut |row, dof, v| {
            dc_entries.push((row, dof, v))
        });
        for &(z, b) in &rows.term.torque {
            let k = (own as isize + z) as usize;
            for &(row, dof, v) in &dc_entries {
                emit(rows.first_row + row, self.tau_index(k, dof), b * v);
            }
        }
    }

    /// First derivatives of the angle rows, by dual numbers on the directors of each
    /// joint's two bodies.
    fn emit_angle_jacobian(&self, x: &[f64], emit: Emit) {
        let system = &self.problem.system;
        let mut qd: Vec<Dual64> = Vec::new();
        let mut loaded = usize::MAX;
        for ar in &self.angle_rows {
            for &(node, sign) in &ar.terms {
                if node == 0 {
                    continue;
                }
                if loaded != node {
                    qd = self.q(x, node).iter().map(|&v| Dual64::from(v)).collect();
                    loaded = node;
                }
                for a in self.angle_coordinates(ar.joint) {
                    qd[a].eps = 1.0;
                    let v = revolute_angle(system, &qd, ar.joint).eps;
                    qd[a].eps = 0.0;
                    emit(ar.row, self.q_index(node, a), sign * v);
                }
            }
        }
    }

    /// sigma Hess J + sum_r lambda_r Hess c_r at x, entries (row, column) of the full
    /// symmetric matrix in a fixed order; the assembly keeps row >= column.
    pub(super) fn emit_hessian(&self, x: &[f64], sigma: f64, lambda: &[f64], emit: Emit) {
        {
            let it = self.controls(x);
            let ctx = self.context();
            let mut sink = super::CriterionHessian {
                t: self,
                emit: &mut *emit,
                factor: 0.0,
            };
            for (w, term) in &self.problem.criterion.terms {
                sink.factor = sigma * w;
                term.hessian(&ctx, &it, &mut sink);
            }
        }
        let (m, n) = (self.m, self.problem.intervals);
        for k in 1..=n {
            for (r, form) in self.forms.rows.iter().enumerate() {
                let mu = lambda[(k - 1) * m + r];
                for &(i, j, v) in &form.hessian {
                    emit(
                        self.q_index(k, form.coords[i]),
                        self.q_index(k, form.coords[j]),
                        mu * v,
                    );
                }
            }
        }
        for rows in &self.dynamics_rows {
            self.emit_dynamics_hessian(
                rows,
                x,
                &lambda[rows.first_row..rows.first_row + self.nq],
                emit,
            );
        }
        self.emit_angle_hessian(x, lambda, emit);
        // Body-rotation rows: d^2 c / dq_{n,c} dq_{n+1,c} = 1 on the body's directors.
        for rr in self.rotation_rows.iter().filter(|r| r.node >= 1) {
            for c in rotation_steps::directors(rr.body) {
                let (a, b) = (self.q_index(rr.node, c), self.q_index(rr.node + 1, c));
                emit(b, a, lambda[rr.row]);
            }
        }
    }

    /// The Hessian of y . (dynamics group): lambda-q entries (H_r y) and the torque
    /// couples' q-q and tau-q entries; mixed partials of distinct symbols go in both orders.
    fn emit_dynamics_hessian(&self, rows: &DynamicsRows, x: &[f64], y: &[f64], emit: Emit) {
        let own = rows.node;
        if own == 0 {
            return;
        }
        let mut hy = [0.0; 24];
        for (r, form) in self.forms.rows.iter().enumerate() {
            let hy = &mut hy[..form.coords.len()];
            hy.fill(0.0);
            for &(i, j, v) in &form.hessian {
                hy[i] += v * y[form.coords[j]];
            }
            let l = rows.first_lambda + r;
            for (&a, &v) in form.coords.iter().zip(hy.iter()) {
                let qa = self.q_index(own, a);
                emit(l, qa, v);
                emit(qa, l, v);
            }
        }
        let qn = self.q(x, own);
        let c = self.couple(rows, x);
        let mut cq_entries = Vec::new();
        self.torques.hessian(
            qn,
            &c,
            y,
            &mut |a, b, v| {
                let (qa, qb) = (self.q_index(own, a), self.q_index(own, b));
                emit(qa, qb, v);
                emit(qb, qa, v);
            },
            &mut |dof, a, v| cq_entries.push((dof, a, v)),
        );
        for &(z, b) in &rows.term.torque {
            let k = (own as isize + z) as usize;
            for &(dof, a, v) in &cq_entries {
                let (t, qa) = (self.tau_index(k, dof), self.q_index(own, a));
                emit(t, qa, b * v);
                emit(qa, t, b * v);
            }
        }
    }

    /// Second derivatives of the angle rows, by hyper-dual numbers on the directors of
    /// each joint's two bodies (every unordered pair once, at row >= column).
    fn emit_angle_hessian(&self, x: &[f64], lambda: &[f64], emit: Emit) {
        let system = &self.problem.system;
        let mut qh: Vec<HyperDual64> = Vec::new();
        let mut loaded = usize::MAX;
        for ar in &self.angle_rows {
            let l = lambda[ar.row];
            let coords = self.angle_coordinates(ar.joint);
            for &(node, sign) in &ar.terms {
                if node == 0 {
                    continue;
                }
                if loaded != node {
                    qh = self
                        .q(x, node)
                        .iter()
                        .map(|&v| HyperDual64::from(v))
                        .collect();
                    loaded = node;
                }
                revolute_angle_hessian(system, &mut qh, ar.joint, &coords, &mut |a, b, v| {
                    let (i, j) = (self.q_index(node, a), self.q_index(node, b));
                    emit(i.max(j), i.min(j), sign * l * v);
                });
            }
        }
    }
}

impl AngleRow {
    /// A bound on theta_j(q_n).
    pub(super) fn bound(node: usize, joint: usize, row: usize, bounds: (f64, f64)) -> Self {
        AngleRow {
            joint,
            row,
            bounds,
            terms: vec![(node, 1.0)],
        }
    }

    /// The step theta_j(q_{n+1}) - theta_j(q_n) within [-delta, delta].
    pub(super) fn step(node: usize, joint: usize, row: usize, delta: f64) -> Self {
        AngleRow {
            joint,
            row,
            bounds: (-delta, delta),
            terms: vec![(node + 1, 1.0), (node, -1.0)],
        }
    }
}
