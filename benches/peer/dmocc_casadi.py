#!/usr/bin/env python3
"""The index-finger DMOCC problem of docs/index_finger.md in CasADi.

The same discrete problem as dmocc builds (spec sections 1-3): director coordinates
q = F(u) in R^36 (absolute nodal reparametrisation of the planar finger), the midpoint
discrete Lagrangian, the reduced forced discrete Euler-Lagrange equations at n = 1..N-1,
the boundary momenta pi_0 = 0 and pi_N = 0, the fingertip target (y and z rows only) and
one of the four criteria (min_effort, min_torque_change, min_kinetic_energy, min_jerk with
the spec's rest nodes). Derivatives come from CasADi's symbolic AD (SX, exact Hessian of
the Lagrangian); the solver is CasADi's bundled Ipopt.

Same as dmocc (src/ocp/solve.rs, src/ocp/transcription.rs):
- variables u_1..u_N then tau_0..tau_{N-1} (u_0 = 0 fixed), rows DEL, pi_0, pi_N, target;
- options tol 1e-8, constr_viol_tol 1e-12, bound_relax_factor 0, mu_strategy adaptive,
  bound_push 1e-8, bound_frac 1e-8, max_iter 3000;
- dmocc's user scaling, replicated by multiplying the objective and the rows by the same
  factors (nlp_scaling_method none here): the objective by
  1/max(|J(x0)|, max_i |dJ/dx_i(x0)| s_i) (s_i = 1 rad for angles, tau_ref for torques),
  the DEL and momentum rows by 1/(dt tau_ref), tau_ref the largest static gravity torque
  at u_0, the target rows by 1/|target|;
- the starting point: a guess.json written by `dmocc solve ... --write-guess`.

Usage: dmocc_casadi.py GUESS.json CRITERION [--json]
Prints the objective (unscaled), Ipopt's status and iterations, the solve time (the
solver call only, not the graph construction) and the build time.
"""
import json
import math
import sys
import time

import casadi as ca
import numpy as np

RHO = 1100.0
G = 9.81
LENGTHS = [0.0466, 0.0272, 0.0184]
RADII = [0.0100, 0.0090, 0.0080]
TARGET = [0.0, 0.049, 0.04]
JOINT_BOUNDS_DEG = [(-45.0, 45.0), (0.0, 100.0), (0.0, 70.0)]
TORQUE_BOUND = 1.0
CRITERIA = ["min_effort", "min_torque_change", "min_kinetic_energy", "min_jerk"]


def bodies():
    """(mass, centre of mass along e_y from the proximal joint, E1, E2, E3) per body."""
    out = []
    for k, (l, r) in enumerate(zip(LENGTHS, RADII)):
        if k < 2:  # solid cylinder along d2
            m = RHO * math.pi * r * r * l
            out.append((m, l / 2, m * r * r / 4, m * l * l / 12, m * r * r / 4))
        else:  # solid cone, base at the DIP joint, apex = fingertip
            m = RHO * math.pi * r * r * l / 3
            out.append((m, l / 4, 3 * m * r * r / 20, 3 * m * l * l / 80, 3 * m * r * r / 20))
    return out


BODIES = bodies()
MASS_DIAG = np.concatenate(
    [np.array([m] * 3 + [e1] * 3 + [e2] * 3 + [e3] * 3) for (m, _, e1, e2, e3) in BODIES]
)
GRAD_V = np.zeros(36)
for _k, (_m, *_rest) in enumerate(BODIES):
    GRAD_V[12 * _k + 2] = _m * G


def rot_x(t):
    """R_x(t): maps e_y to (0, cos t, sin t)."""
    c, s = ca.cos(t), ca.sin(t)
    return ca.vertcat(
        ca.horzcat(1, 0, 0), ca.horzcat(0, c, -s), ca.horzcat(0, s, c)
    )


def configuration(u):
    """q = F(u) (36) and the fingertip x_tip(u) (3)."""
    q = []
    origin = ca.DM.zeros(3)
    angle = 0
    tip = None
    for k, (_m, c, *_e) in enumerate(BODIES):
        angle = angle + u[k]
        r = rot_x(angle)
        phi = origin + r[:, 1] * c
        q += [phi, r[:, 0], r[:, 1], r[:, 2]]
        origin = origin + r[:, 1] * LENGTHS[k]
        tip = origin
    return ca.vertcat(*q), tip


def build(n_intervals, criterion, u0_guess, tau_guess):
    """The scaled NLP, its bounds and the starting point."""
    dt = 1.0 / n_intervals
    d = 3
    us = ca.SX.sym("u", d, n_intervals)  # u_1..u_N
    ts = ca.SX.sym("tau", d, n_intervals)  # tau_0..tau_{N-1}
    U = [ca.DM.zeros(d)] + [us[:, k] for k in range(n_intervals)]
    T = [ts[:, k] for k in range(n_intervals)]
    # F and P = DF per node through one CasADi Function (evaluated symbolically per node).
    uf = ca.SX.sym("uf", d)
    qf, tipf = configuration(uf)
    F = ca.Function("F", [uf], [qf, ca.jacobian(qf, uf), tipf])
    Q, P, X = [], [], []
    for un in U:
        q, p, x = F(un)
        Q.append(q)
        P.append(p)
        X.append(x)
    M = ca.DM(MASS_DIAG)
    gv = ca.DM(GRAD_V)

    def d1(qa, qb):  # D1 L_d(qa, qb)
        return -M * (qb - qa) / dt - dt / 2 * gv

    def d2(qa, qb):  # D2 L_d(qa, qb)
        return M * (qb - qa) / dt - dt / 2 * gv

    N = n_intervals
    pi = [P[0].T @ (-d1(Q[0], Q[1])) - dt / 2 * T[0]]
    pi += [P[k].T @ d2(Q[k - 1], Q[k]) + dt / 2 * T[k - 1] for k in range(1, N + 1)]
    dels = [
        P[k].T @ (d2(Q[k - 1], Q[k]) + d1(Q[k], Q[k + 1])) + dt / 2 * (T[k - 1] + T[k])
        for k in range(1, N)
    ]
    if criterion == "min_effort":
        J = dt * sum(ca.dot(t, t) for t in T)
    elif criterion == "min_torque_change":
        J = 0.5 * dt * sum(ca.sumsqr((T[k + 1] - T[k]) / dt) for k in range(N - 1))
    elif criterion == "min_kinetic_energy":
        J = 0
        for k in range(N + 1):
            mr = P[k].T @ ca.diag(M) @ P[k]
            J += ca.dot(pi[k], ca.solve(mr, pi[k]))
        J = 0.5 * dt * J
    elif criterion == "min_jerk":
        xs = [X[0], X[0]] + X + [X[N], X[N]]  # x_{-2}..x_{N+2}
        J = 0
        for i in range(N + 2):  # n = -2..N-1
            j = (xs[i + 3] - 3 * xs[i + 2] + 3 * xs[i + 1] - xs[i]) / dt**3
            J += ca.sumsqr(j)
        J = dt * J
    else:
        raise SystemExit(f"unknown criterion {criterion}")

    x = ca.vertcat(ca.vec(us), ca.vec(ts))  # u_1, u_2, ..., then tau_0, ...
    x0 = np.concatenate([np.asarray(u0_guess[1:]).ravel(), np.asarray(tau_guess).ravel()])
    n_u = d * N
    # dmocc's automatic scaling (src/ocp/transcription.rs automatic_scaling).
    tau_ref = float(np.max(np.abs(np.asarray(P[0]).T @ GRAD_V)))  # P[0] is numeric (u_0 = 0)
    jfun = ca.Function("J", [x], [J, ca.gradient(J, x)])
    j0, g0 = jfun(x0)
    j0 = float(j0)
    g0 = np.asarray(g0).ravel()
    sens = np.max(np.abs(g0) * np.where(np.arange(len(x0)) >= n_u, tau_ref, 1.0))
    f_ref = max(abs(j0), sens)
    obj_scale = 1.0 / f_ref if math.isfinite(f_ref) and f_ref > 1e-300 else 1.0
    dyn_scale = 1.0 / (dt * tau_ref)
    target_scale = 1.0 / max(np.linalg.norm(TARGET), 1e-2)
    rows = dels + [pi[0], pi[N]]
    g = ca.vertcat(
        dyn_scale * ca.vertcat(*rows),
        target_scale * (X[N][1:3] - ca.DM(TARGET[1:3])),
    )
    lo = [math.radians(a) for a, _ in JOINT_BOUNDS_DEG]
    hi = [math.radians(b) for _, b in JOINT_BOUNDS_DEG]
    lbx = np.concatenate([np.tile(lo, N), -TORQUE_BOUND * np.ones(d * N)])
    ubx = np.concatenate([np.tile(hi, N), TORQUE_BOUND * np.ones(d * N)])
    nlp = {"x": x, "f": obj_scale * J, "g": g}
    return nlp, x0, lbx, ubx, obj_scale


def solve(guess_path, criterion):
    """Builds and solves; returns a dict of results."""
    with open(guess_path) as f:
        guess = json.load(f)
    n = int(guess["N"])
    t0 = time.perf_counter()
    nlp, x0, lbx, ubx, obj_scale = build(n, criterion, guess["u"], guess["tau"])
    opts = {
        "ipopt.tol": 1e-8,
        "ipopt.constr_viol_tol": 1e-12,
        "ipopt.bound_relax_factor": 0.0,
        "ipopt.mu_strategy": "adaptive",
        "ipopt.bound_push": 1e-8,
        "ipopt.bound_frac": 1e-8,
        "ipopt.max_iter": 3000,
        "ipopt.nlp_scaling_method": "none",
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "print_time": False,
    }
    solver = ca.nlpsol("solver", "ipopt", nlp, opts)
    build_seconds = time.perf_counter() - t0
    t1 = time.perf_counter()
    sol = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=0, ubg=0)
    solve_seconds = time.perf_counter() - t1
    stats = solver.stats()
    callbacks = sum(
        v for k, v in stats.items() if k.startswith("t_wall_nlp_") and isinstance(v, float)
    )
    return {
        "criterion": criterion,
        "N": n,
        "status": stats.get("return_status"),
        "success": bool(stats.get("success")),
        "objective": float(sol["f"]) / obj_scale,
        "iterations": int(stats.get("iter_count", -1)),
        "solve_seconds": solve_seconds,
        "callback_seconds": callbacks,
        "build_seconds": build_seconds,
        "casadi": ca.__version__,
    }


def main():
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    r = solve(sys.argv[1], sys.argv[2])
    if "--json" in sys.argv:
        print(json.dumps(r))
    else:
        for k, v in r.items():
            print(f"{k:16} {v}")


if __name__ == "__main__":
    main()
