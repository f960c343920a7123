#!/usr/bin/env python3
"""dmocc's discrete problem for any scenario tree, in CasADi SX, solved by CasADi's Ipopt.

    dmocc_casadi.py SCENARIO.toml CRITERION DIR [--json]

DIR holds what `dmocc solve SCENARIO --criterion CRITERION --starts 1 --write-guess
--write-nlp --out DIR` writes: guess.json (the start: u_0 is read from it) and
nlp_start.json (the scaled NLP as dmocc hands it to Ipopt: the factors s_f, s_r, d, the
scaled start x~_0 = d x_0, bounds, f~(x~_0), g~(x~_0) and the Ipopt options).

The model (peer_model.py) is built from the scenario file alone; the NLP is dmocc's reduced
transcription (src/ocp/transcription.rs, src/mechanics/equations_of_motion.rs,
src/ocp/rotation_steps.rs, src/ocp/criteria/, src/ocp/lifted_jerk.rs), variable by variable
and row by row:
- variables u_1..u_N, then tau_0..tau_{N-1} (d each), then for min_jerk the lifted third
  differences k_s, s = -2..N-1 (3 each);
- rows: the reduced DEL at n = 1..N-1,
    P_n^T [-M (q_{n+1} - 2 q_n + q_{n-1})/dt - dt grad V]
    - dt/2 K ((u_{n-1} + 2 u_n + u_{n+1})/2 - 2 u_r) - C (u_{n+1} - u_{n-1})/2
    + dt/2 (tau_{n-1} + tau_n) = 0,
  the left momentum at t_0 and the right momentum at t_N equal to the given ones,
    pi_0 = P_0^T [M (q_1 - q_0)/dt + dt/2 grad V] + dt/2 K ((u_0 + u_1)/2 - u_r)
           + C (u_1 - u_0)/2 - dt/2 tau_0,
    pi_N = P_N^T [M (q_N - q_{N-1})/dt - dt/2 grad V] - dt/2 K ((u_{N-1} + u_N)/2 - u_r)
           - C (u_N - u_{N-1})/2 + dt/2 tau_{N-1},
  the target points' moving components x(u_N) - x_target, the per-step bounds
  -Delta <= u_{n+1,i} - u_{n,i} <= Delta (n = 0..N-1, every rotational coordinate), the
  body-rotation rows sum_i d_i^b(q_n) . d_i^b(q_{n+1}) >= 1 + 2 cos Delta (n = 0..N-1,
  every rotating body), then for min_jerk k_s - sum_m c_{sm} x(u_m) = 0 (the integer
  stencil (-1, 3, -3, 1) with the rest nodes merged in);
- criteria: min_effort dt sum |tau_n|^2; min_torque_change 1/2 dt sum |(tau_{n+1} -
  tau_n)/dt|^2; min_kinetic_energy 1/2 dt sum_{n=0..N} pi_n^T (P^T M P)^{-1} pi_n (pi_0 the
  left, pi_n the right transform); min_jerk sum_s |k_s|^2 / dt^5 (its value reported from
  the positions, dt sum_s |sum_m c_{sm} x_m / dt^3|^2, as dmocc reports it);
- the scaled NLP in x~ = d x: s_f J(x), s_r g(x), bounds d x_L, d x_U, s_r g_L, s_r g_U,
  with (s_f, s_r, d) computed here from the start as dmocc's automatic scaling does (see
  `scaling`); Ipopt's options are dmocc's from nlp_start.json (nlp_scaling_method none:
  the problem is handed scaled).

Before solving it checks that the problem is dmocc's: the sizes, every bound, the scaling
(x~_0, s_f, s_r, d, tau_ref; relative), f~(x~_0) (relative) and every g~_r(x~_0)
(absolute, on the scaled rows) against nlp_start.json: only u_0..u_N and tau of the start
(guess.json) and Ipopt's options are taken from dmocc.
Prints one JSON line with --json (with the structural nonzeros of the constraint Jacobian
and of the Hessian's triangle that CasADi hands Ipopt).
"""
import json
import math
import os
import sys
import time

import casadi as ca
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from peer_model import Model  # noqa: E402

CRITERIA = ["min_effort", "min_torque_change", "min_kinetic_energy", "min_jerk"]


def stencils(n):
    """The rest-node jerk stencils with dt = 1: (node, coefficient) per s = -2..N-1."""
    out = []
    for start in range(-2, n):
        s = []
        for k, c in enumerate((-1.0, 3.0, -3.0, 1.0)):
            m = min(max(start + k, 0), n)
            for e in s:
                if e[0] == m:
                    e[1] += c
                    break
            else:
                s.append([m, c])
        out.append([(m, c) for m, c in s if c != 0.0])
    return out


class Nlp:
    """The physical NLP of a model and criterion as CasADi expressions of x (unscaled)."""

    def __init__(self, model, criterion, u0):
        self.model = md = model
        n, d = md.intervals, md.dofs
        self.dt = dt = md.duration / n
        lifted = criterion == "min_jerk"
        n_k = 3 * (n + 2) if lifted else 0
        self.nx = d * n + d * n + n_k
        self.x = x = ca.SX.sym("x", self.nx)
        U = [ca.DM(u0)] + [x[d * k:d * (k + 1)] for k in range(n)]
        T = [x[d * n + d * k:d * n + d * (k + 1)] for k in range(n)]
        uf = ca.SX.sym("uf", d)
        qf = md.configuration([uf[i] for i in range(d)])
        F = ca.Function("F", [uf], [qf, ca.jacobian(qf, uf)])
        Q, P = [], []
        for un in U:
            q, p = F(un)
            Q.append(q)
            P.append(p)
        M = ca.DM(md.mass_diagonal())
        gv = ca.DM(md.potential_gradient())
        K, C, ur = ca.DM(md.stiffness), ca.DM(md.damping), ca.DM(md.rest)
        springs = any(md.stiffness) or any(md.damping)

        def left(k):  # pi_k^- (left momentum), k <= N-1
            e = ca.mtimes(P[k].T, M * (Q[k + 1] - Q[k]) / dt + dt / 2 * gv) - dt / 2 * T[k]
            if springs:
                e += dt / 2 * K * ((U[k] + U[k + 1]) / 2 - ur) + C * (U[k + 1] - U[k]) / 2
            return e

        def right(k):  # pi_k^+ (right momentum), k >= 1
            e = ca.mtimes(P[k].T, M * (Q[k] - Q[k - 1]) / dt - dt / 2 * gv) + dt / 2 * T[k - 1]
            if springs:
                e += -dt / 2 * K * ((U[k - 1] + U[k]) / 2 - ur) - C * (U[k] - U[k - 1]) / 2
            return e

        rows, lo, hi, kinds = [], [], [], []

        def add(expr, lower, upper, kind):
            rows.append(expr)
            size = expr.shape[0]
            kinds.extend([kind] * size)
            lo.extend([lower] * size if np.isscalar(lower) else list(lower))
            hi.extend([upper] * size if np.isscalar(upper) else list(upper))

        for k in range(1, n):
            e = ca.mtimes(P[k].T, -M * (Q[k + 1] - 2 * Q[k] + Q[k - 1]) / dt - dt * gv)
            e += dt / 2 * (T[k - 1] + T[k])
            if springs:
                e += -dt / 2 * K * ((U[k - 1] + 2 * U[k] + U[k + 1]) / 2 - 2 * ur)
                e += -C * (U[k + 1] - U[k - 1]) / 2
            add(e, 0.0, 0.0, "dynamics")
        if md.momenta[0] is not None:
            add(left(0) - ca.DM(md.momenta[0]), 0.0, 0.0, "dynamics")
        if md.momenta[1] is not None:
            add(right(n) - ca.DM(md.momenta[1]), 0.0, 0.0, "dynamics")
        for body, point, position in md.targets:
            xn = md.point(Q[n], body, point)
            for c in range(3):
                if ca.depends_on(xn[c], x):
                    add(xn[c] - position[c], 0.0, 0.0, "target")
        if md.max_step is not None:
            rot = [i for i in range(d) if md.rotational[i]]
            for k in range(n):
                for i in rot:
                    add(U[k + 1][i] - U[k][i], -md.max_step, md.max_step, "step")
            bound = 1.0 + 2.0 * math.cos(md.max_step)
            bodies = md.rotating_bodies()
            for k in range(n):
                for b in bodies:
                    s = slice(12 * b + 3, 12 * b + 12)
                    add(ca.dot(Q[k][s], Q[k + 1][s]), bound, math.inf, "step")
        if criterion == "min_effort":
            J = dt * sum(ca.sumsqr(t) for t in T)
            report = J
        elif criterion == "min_torque_change":
            J = 0.5 / dt * sum(ca.sumsqr(T[k + 1] - T[k]) for k in range(n - 1))
            report = J
        elif criterion == "min_kinetic_energy":
            J = 0
            for k in range(n + 1):
                pi = left(0) if k == 0 else right(k)
                mr = ca.mtimes(P[k].T, ca.mtimes(ca.diag(M), P[k]))
                J += ca.dot(pi, ca.solve(mr, pi))
            J = 0.5 * dt * J
            report = J
        elif criterion == "min_jerk":
            if md.jerk_point is None:
                raise SystemExit("peer: min_jerk needs a target or criterion.jerk_body")
            body, point = md.jerk_point
            X = [md.point(q, body, point) for q in Q]
            ks = x[2 * d * n:]
            report = 0
            for s, st in enumerate(stencils(n)):
                d3 = sum(c * X[m] for m, c in st)
                add(ks[3 * s:3 * s + 3] - d3, 0.0, 0.0, "target")
                report += ca.sumsqr(d3 / dt**3)
            report = dt * report
            J = ca.sumsqr(ks) / dt**5
        else:
            raise SystemExit(f"peer: unknown criterion {criterion}")
        self.J, self.report = J, report
        self.kinds = kinds
        self.lifted, self.n_k, self.Q0, self.P0 = lifted, n_k, Q[0], P[0]
        self.del_rows = d * (n - 1)
        self.g = ca.vertcat(*rows)
        self.g_lower, self.g_upper = np.array(lo), np.array(hi)
        jl = [b[0] for b in md.joint_bounds] * n
        ju = [b[1] for b in md.joint_bounds] * n
        tl = [b[0] for b in md.torque_bounds] * n
        tu = [b[1] for b in md.torque_bounds] * n
        self.x_lower = np.array(jl + tl + [-math.inf] * n_k)
        self.x_upper = np.array(ju + tu + [math.inf] * n_k)


def scaling(nlp, guess):
    """dmocc's automatic scaling from the start (transcription.rs `automatic_scaling`,
    lifted_jerk.rs `scaling`): (x_0, s_f, s_r, d, tau_ref).

    L = max_k max(|phi_k(u_0)|, sqrt(2 tr E_k / m_k)); tau_ref = max of the start's inverse
    dynamics (the DEL rows with zero torques over dt), the static torque |P_0^T grad V| and
    the floor lambda_max(P_0^T M P_0) / T^2; d = 1 (angles), 1/tau_ref (torques),
    sqrt(2 s_f / dt^5) (lifted k, weight 1: the scaled curvature of k is 1); s_r = 1/(dt tau_ref) (DEL and momentum rows),
    1/max(|x_target|, L/1000) (target and lifted rows), 1 (step rows);
    s_f = 1/max(|J(x_0)|, max_i |dJ/dx_i(x_0)| s_i) with s_i = 1 rad or tau_ref (1/|J(x_0)|
    for the lifted jerk).
    """
    md, n, dof = nlp.model, nlp.model.intervals, nlp.model.dofs
    q0 = np.asarray(ca.evalf(nlp.Q0)).ravel()
    p0 = np.asarray(ca.evalf(nlp.P0))
    length = 0.0
    for k, b in enumerate(md.bodies):
        length = max(length, np.linalg.norm(q0[12 * k:12 * k + 3]),
                     math.sqrt(2.0 * sum(b["euler"]) / b["mass"]))
    u = np.concatenate([np.asarray(v, dtype=float) for v in guess["u"][1:]])
    tau = np.concatenate([np.asarray(v, dtype=float) for v in guess["tau"]])
    g_of = ca.Function("g_of", [nlp.x], [nlp.g, nlp.J, ca.gradient(nlp.J, nlp.x)])
    bare = np.concatenate([u, np.zeros_like(tau), np.zeros(nlp.n_k)])
    g_bare = np.asarray(g_of(bare)[0]).ravel()
    tau_ref = float(np.max(np.abs(g_bare[:nlp.del_rows]), initial=0.0)) / nlp.dt
    tau_ref = max(tau_ref, float(np.max(np.abs(p0.T @ md.potential_gradient()))))
    mr = p0.T @ np.diag(md.mass_diagonal()) @ p0
    tau_ref = max(tau_ref, float(np.max(np.linalg.eigvalsh(mr))) / md.duration**2)
    d = np.concatenate([np.ones(dof * n), np.full(dof * n, 1.0 / tau_ref),
                        np.full(nlp.n_k, nlp.dt**-2.5)])
    k0 = np.zeros(nlp.n_k)
    if nlp.lifted:
        # k_0 = the stencils of the start's positions: the lifted rows' residual is k - d3.
        g_start = np.asarray(g_of(np.concatenate([u, tau, k0]))[0]).ravel()
        k0 = -g_start[len(g_start) - nlp.n_k:]
    x0 = np.concatenate([u, tau, k0])
    _, j0, grad = g_of(x0)
    j0, grad = float(j0), np.asarray(grad).ravel()
    units = np.concatenate([np.ones(dof * n), np.full(dof * n, tau_ref), np.zeros(nlp.n_k)])
    f_ref = abs(j0) if nlp.lifted else max(abs(j0), float(np.max(np.abs(grad) * units)))
    s_f = 1.0 / f_ref if math.isfinite(f_ref) and f_ref > 0.0 else 1.0
    if nlp.n_k:
        d[len(d) - nlp.n_k:] = math.sqrt(2.0 * s_f / nlp.dt ** 5)
    target = 1.0 / max([np.linalg.norm(t[2]) for t in md.targets] + [1e-3 * length])
    factor = {"dynamics": 1.0 / (nlp.dt * tau_ref), "target": target, "step": 1.0}
    s_r = np.array([factor[k] for k in nlp.kinds])
    return x0, s_f, s_r, d, tau_ref


def as_array(values, sign):
    """A bound list with null for an infinite bound."""
    return np.array([sign * math.inf if v is None else v for v in values], dtype=float)


def scaling_gap(dump, x0, sf, sr, d, tau_ref):
    """The largest relative difference of the start x~_0, s_f, s_r, d and tau_ref from
    dmocc's."""
    def rel(a, b):
        a, b = np.atleast_1d(np.asarray(a, dtype=float)), np.atleast_1d(np.asarray(b, dtype=float))
        if a.shape != b.shape:
            return math.inf
        scale = np.maximum(np.maximum(np.abs(a), np.abs(b)), 1e-300)
        return float(np.max(np.abs(a - b) / scale, initial=0.0))

    return max(rel(x0, dump["x0"]), rel(sf, dump["objective_factor"]),
               rel(sr, dump["row_factors"]), rel(d, dump["variable_factors"]),
               rel(tau_ref, dump["scaling"]["reference_torque"]))


def start_checks(nlp, dump, fg, x0):
    """Sizes, bounds, f~(x~_0) and g~(x~_0) against dmocc's nlp_start.json."""
    n, m = nlp.nx, nlp.g.shape[0]
    if (n, m) != (dump["variables"], dump["constraints"]):
        raise SystemExit(f"peer: {n} variables and {m} rows, dmocc has "
                         f"{dump['variables']} and {dump['constraints']}")
    d = np.array(dump["variable_factors"])
    sr = np.array(dump["row_factors"])

    def gap(a, b):
        same = (a == b) | (np.isinf(a) & np.isinf(b) & (np.sign(a) == np.sign(b)))
        with np.errstate(invalid="ignore"):
            return float(np.max(np.where(same, 0.0, np.abs(a - b)), initial=0.0))

    bounds = max(
        gap(nlp.x_lower * d, as_array(dump["x_lower"], -1)),
        gap(nlp.x_upper * d, as_array(dump["x_upper"], 1)),
        gap(nlp.g_lower * sr, as_array(dump["g_lower"], -1)),
        gap(nlp.g_upper * sr, as_array(dump["g_upper"], 1)),
    )
    f0, g0 = fg(x0)
    f0 = float(f0)
    g0 = np.asarray(g0).ravel()
    gd = np.array(dump["g0"])
    return {
        "bounds_gap": bounds,
        "f0_rel": abs(f0 - dump["f0"]) / max(abs(dump["f0"]), 1e-300),
        "g0_gap": float(np.max(np.abs(g0 - gd), initial=0.0)),
        "g0_rel": float(np.max(np.abs(g0 - gd) / np.maximum(1.0, np.abs(gd)), initial=0.0)),
    }


def solve(scenario, criterion, folder):
    """Builds, checks and solves; returns a dict of results."""
    with open(os.path.join(folder, "guess.json")) as f:
        guess = json.load(f)
    with open(os.path.join(folder, "nlp_start.json")) as f:
        dump = json.load(f)
    t0 = time.perf_counter()
    model = Model(scenario)
    if int(guess["N"]) != model.intervals:
        model.intervals = int(guess["N"])
    nlp = Nlp(model, criterion, guess["u"][0])
    x_start, sf, sr, d, tau_ref = scaling(nlp, guess)
    xs = ca.SX.sym("xs", nlp.nx)
    x_of = ca.Function("x_of", [nlp.x], [nlp.J, nlp.g, nlp.report])
    J, g, report = x_of(xs / ca.DM(d))
    f = sf * J
    gs = ca.DM(sr) * g
    solver = ipopt_solver(xs, f, gs, dump)
    build_seconds = time.perf_counter() - t0
    x0 = d * x_start
    checks = start_checks(nlp, dump, ca.Function("fg", [xs], [f, gs]), x0)
    checks["scaling_gap"] = scaling_gap(dump, x0, sf, sr, d, tau_ref)
    return run_solver(solver, (xs, report), x0, (nlp, d, sr),
                      (scenario, criterion, model.intervals, build_seconds), checks)


def ipopt_solver(xs, f, gs, dump):
    """CasADi's Ipopt for min f(xs) s.t. the rows gs, with the Ipopt options dmocc wrote in
    nlp_start.json (`dump`), quiet."""
    opts = {f"ipopt.{k}": v for k, v in dump["ipopt_options"]}
    opts.update({"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False})
    return ca.nlpsol("solver", "ipopt", {"x": xs, "f": f, "g": gs}, opts)


def run_solver(solver, objective, x0, scaled, case, checks):
    """Solves from x0 within the scaled bounds and returns the race's result row.

    objective = (xs, the expression reported as the objective), scaled = (nlp, d, s_r):
    bounds lbx = x_lower d, lbg = g_lower s_r (and the upper ones); case = (scenario path,
    criterion, N, build seconds); checks: the start checks, appended to the row."""
    xs, expr = objective
    nlp, d, sr = scaled
    scenario, criterion, intervals, build_seconds = case
    t1 = time.perf_counter()
    sol = solver(x0=x0, lbx=nlp.x_lower * d, ubx=nlp.x_upper * d,
                 lbg=nlp.g_lower * sr, ubg=nlp.g_upper * sr)
    solve_seconds = time.perf_counter() - t1
    stats = solver.stats()
    callbacks = sum(v for k, v in stats.items()
                    if k.startswith("t_wall_nlp_") and isinstance(v, float))
    return {
        "scenario": os.path.basename(scenario),
        "criterion": criterion,
        "N": intervals,
        "status": stats.get("return_status"),
        "success": bool(stats.get("success")),
        "objective": float(ca.Function("objective", [xs], [expr])(sol["x"])),
        "iterations": int(stats.get("iter_count", -1)),
        "solve_seconds": solve_seconds,
        "build_seconds": build_seconds,
        "callback_seconds": callbacks,
        "jacobian_nonzeros": solver.get_function("nlp_jac_g").sparsity_out(1).nnz(),
        "hessian_nonzeros": solver.get_function("nlp_hess_l").sparsity_out(0).nnz(),
        "variables": nlp.nx,
        "constraints": int(nlp.g.shape[0]),
        "casadi": ca.__version__,
        **checks,
    }


def main(solve=None, doc=None):
    """`PEER SCENARIO CRITERION FOLDER [--json]`: solve and print the result row."""
    solve, doc = solve or globals()["solve"], doc or __doc__
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if len(args) != 3:
        raise SystemExit(doc)
    r = solve(*args)
    if "--json" in sys.argv:
        print(json.dumps(r))
    else:
        for k, v in r.items():
            print(f"{k:16} {v}")


if __name__ == "__main__":
    main()
