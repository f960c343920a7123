#!/usr/bin/env python3
"""dmocc's muscle-driven discrete problem in CasADi SX, solved by CasADi's Ipopt.

    muscle_casadi.py SCENARIO.toml CRITERION DIR [--json]

CRITERION is min_excitation or min_activation (exponent 2, every muscle weight 1: the
criteria `dmocc solve --criterion` names). DIR holds what `dmocc solve SCENARIO --criterion
CRITERION --starts 1 --write-guess --write-nlp --out DIR` writes: guess.json (u_0..u_N of
the start are read from it) and nlp_start.json (the scaled NLP as dmocc hands it to Ipopt:
s_f, s_r, d, x~_0, bounds, f~(x~_0), g~(x~_0), the row groups and the Ipopt options).

The model is built from the scenario file alone: the skeleton by peer_model.py and the
torque transcription's rows by dmocc_casadi.py's `Nlp` (the reduced DEL, pi_0, pi_N, the
target's moving components, the per-step rows when on), the muscles here
(src/actuation/, src/ocp/muscle_driven/nlp.rs, docs/muscle_finger.md; De Groote et al.
2016, rigid tendon, OpenSim's constants). As in dmocc, the net joint torques tau_n stay
variables and are tied to the muscles by equality rows:
- variables (layout.rs): u_1..u_N (d each), tau_0..tau_{N-1} (d each), a_0..a_N (M each),
  e_0..e_{N-1} (M each); bounds: the joint bounds on u, none on tau (the muscle problem
  lifts the torque bounds), a_n in [a_lo, a_hi], e_n in [e_lo, e_hi] ([activation]
  activation_bounds and excitation_bounds, default [0.01, 1]);
- rows: the skeleton's (dmocc_casadi.py's docstring), then
  torque rows   tau_{n,j} - sum_m r_mj F_m(u_{n+1/2}, du_n, a_{n+1/2,m}) = 0
                (n = 0..N-1, j = 0..d-1), with u_{n+1/2} = (u_n + u_{n+1})/2,
                du_n = (u_{n+1} - u_n)/dt, a_{n+1/2} = (a_n + a_{n+1})/2,
  activation rows (a_{n+1,m} - a_{n,m})/dt - da/dt(e_{n,m}, a_{n+1/2,m}) = 0
                (n = 0..N-1, m = 0..M-1),
  initial rows  a_{0,m} - e_{0,m} = 0 (m = 0..M-1);
- the muscle force (rigid tendon, constant moment arms r_m, l_0 = l_opt cos(alpha0)):
  x = l_0 - r_m . u, xdot = -r_m . du, w = l_opt sin(alpha0), l_M = sqrt(x^2 + w^2),
  cos(alpha) = x / l_M, l~ = l_M / l_opt, v~ = xdot cos(alpha) / v_max (v_max = 10 l_opt/s
  unless given), F = F_max (a f_L(l~) f_V(v~) + f_PE(l~) + beta v~) cos(alpha) (beta =
  0.01 unless given), with
  f_L(l) = sum_i b1i exp(-1/2 (l - b2i)^2 / (b3i + b4i l)^2),
  f_PE(l) = (exp(4 (l - 1)/0.6) - c) / (exp(4) - c), c = exp(4 (0.2 - 1)/0.6),
  f_V(v) = d1 ln((d2 v + d3) + sqrt((d2 v + d3)^2 + 1)) + d4;
- activation dynamics: f = 1/2 tanh(b (e - a)), k = 1/2 + 3/2 a,
  da/dt = [(f + 1/2)/(tau_a k) + k (1/2 - f)/tau_d] (e - a);
- criteria: min_excitation J = dt sum_n sum_m e_{n,m}^2, min_activation
  J = dt sum_n sum_m a_{n+1/2,m}^2 (dmocc's skeleton criterion is min_effort with weight 0);
- the start (solve.rs `default_start`): u_n of guess.json, a_n = e_n = 0.05 (clamped into
  their bounds), tau_n = sum_m r_m F_m along it (the torque rows hold at the start);
- the scaled NLP (nlp.rs `scaling`, `automatic_objective_scale`): d = 1 (the muscle solve
  scales no variable), s_r the skeleton's (1/(dt tau_ref) on the DEL and momentum rows,
  1/max(|x_target|, L/1000) on the target rows, 1 on the step rows; tau_ref and L from the
  start as dmocc_casadi.py's `scaling` computes them), 1/tau_ref on the torque rows, dt on
  the activation rows, 1 on the initial rows;
  s_f = 1/max(|J(x_0)|, max_i |dJ/dx_i(x_0)| s_i), s_i = tau_ref for torques, 1 otherwise.

Before solving it checks that the problem is dmocc's: the sizes, every bound, x~_0, s_f,
s_r, d and tau_ref (relative), f~(x~_0) (relative) and every g~_r(x~_0) (absolute and
relative, also per row group) against nlp_start.json; only u_0..u_N of the start and
Ipopt's options are taken from dmocc. At the start the muscle rows vanish (tau_0 is the
muscles' torque, a = e), so when DIR also holds dmocc's solution.json the peer's rows and J
are evaluated at dmocc's optimum as well (`dmocc_optimum_rows`: the largest violation of
each row group, scaled; `dmocc_optimum_j_rel`). Not modelled (they stop with a message): polynomial
muscle paths (length_polynomial), reserves, exponents and muscle weights other than 2 and 1.
Prints one JSON line with --json (the keys of dmocc_casadi.py's).
"""
import json
import math
import os
import sys
import time

import casadi as ca
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dmocc_casadi import (  # noqa: E402
    Nlp, ipopt_solver, main as peer_main, run_solver, scaling as skeleton_scaling, scaling_gap,
    start_checks)
from peer_model import Model  # noqa: E402

CRITERIA = ["min_excitation", "min_activation"]

# De Groote et al. 2016 with OpenSim's constants (src/actuation/curves.rs).
FORCE_LENGTH = [
    (0.8150671134243542, 1.055033428970575, 0.162384573599574, 0.063303448465465),
    (0.433004984392647, 0.716775413397760, -0.029947116970696, 0.200356847296188),
    (0.1, 1.0, 0.353553390593274, 0.0),
]
FORCE_VELOCITY = (-0.3211346127989808, -8.149, -0.374, 0.8825327733249912)
PASSIVE_STRAIN, PASSIVE_SHAPE, PASSIVE_MIN_LENGTH = 0.6, 4.0, 0.2
FIBRE_DAMPING = 0.01
MAX_CONTRACTION_VELOCITY = 10.0  # optimal fibre lengths per second
GUESS_ACTIVATION = 0.05  # solve.rs GUESS_ACTIVATION


def active_force_length(l):
    """f_L(l) = sum_i b1i exp(-1/2 (l - b2i)^2 / (b3i + b4i l)^2)."""
    f = 0
    for b1, b2, b3, b4 in FORCE_LENGTH:
        width = l * b4 + b3
        dev = l - b2
        f += ca.exp(-(dev * dev) / (width * width) * 0.5) * b1
    return f


def passive_force_length(l):
    """f_PE(l) = (exp(kPE (l - 1)/e0) - c) / (exp(kPE) - c), c = exp(kPE (0.2 - 1)/e0)."""
    c = math.exp(PASSIVE_SHAPE * (PASSIVE_MIN_LENGTH - 1.0) / PASSIVE_STRAIN)
    return (ca.exp((l - 1.0) * (PASSIVE_SHAPE / PASSIVE_STRAIN)) - c) / (math.exp(PASSIVE_SHAPE) - c)


def force_velocity(v):
    """f_V(v) = d1 ln((d2 v + d3) + sqrt((d2 v + d3)^2 + 1)) + d4."""
    d1, d2, d3, d4 = FORCE_VELOCITY
    s = v * d2 + d3
    return ca.log(s + ca.sqrt(s * s + 1.0)) * d1 + d4


class Muscles:
    """The scenario's [[muscles]] and [activation] (scenario/muscles.rs), in SI units."""

    def __init__(self, model):
        spec = model.spec
        names = []
        for j in spec["joints"]:
            dofs = {"revolute": 1, "universal": 2, "fixed": 0}[j["type"]]
            if dofs == 1:
                names.append(j.get("dof_names", [j["name"]])[0])
            elif dofs:
                if "dof_names" not in j:
                    raise SystemExit(f"peer: joint {j['name']}: name its coordinates (dof_names)")
                names += list(j["dof_names"])
        self.dofs = len(names)
        if spec.get("reserves"):
            raise SystemExit("peer: reserves are not modelled")
        self.units = []
        for m in spec["muscles"]:
            if "length_polynomial" in m:
                raise SystemExit(f"peer: muscle {m['name']}: polynomial paths are not modelled")
            r = [0.0] * self.dofs
            for name, v in m["moment_arms"].items():
                r[names.index(name)] = float(v)
            l_opt = float(m["optimal_fibre_length"])
            alpha = float(m.get("pennation_angle", 0.0))
            self.units.append({
                "name": m["name"], "f_max": float(m["max_isometric_force"]), "l_opt": l_opt,
                "l0": l_opt * math.cos(alpha), "w": l_opt * math.sin(alpha), "r": r,
                "v_max": float(m.get("max_contraction_velocity", MAX_CONTRACTION_VELOCITY * l_opt)),
                "beta": float(m.get("fibre_damping", FIBRE_DAMPING)),
            })
        a = spec.get("activation", {})
        self.tau_a = float(a.get("activation_time", 0.015))
        self.tau_d = float(a.get("deactivation_time", 0.060))
        self.b = float(a.get("smoothness", 10.0))
        self.e_bounds = tuple(a.get("excitation_bounds", (0.01, 1.0)))
        self.a_bounds = tuple(a.get("activation_bounds", (0.01, 1.0)))
        c = spec.get("criterion", {})
        for t in c.get("terms", []):
            if t.get("exponent", 2.0) != 2.0 or "muscle_weights" in t:
                raise SystemExit("peer: muscle exponents and weights are not modelled")

    def __len__(self):
        return len(self.units)

    def force(self, m, u, du, a):
        """F_m = F_max (a f_L(l~) f_V(v~) + f_PE(l~) + beta v~) cos(alpha) at u, du, a."""
        mu = self.units[m]
        x, rate = mu["l0"], 0
        for rj, uj, vj in zip(mu["r"], u, du):
            if rj != 0.0:
                x = x - uj * rj
                rate = rate - rj * vj
        lm = ca.sqrt(x * x + mu["w"] ** 2)
        cos = x / lm
        length = lm / mu["l_opt"]
        velocity = rate * cos / mu["v_max"]
        return (a * active_force_length(length) * force_velocity(velocity)
                + passive_force_length(length) + velocity * mu["beta"]) * cos * mu["f_max"]

    def interval_net_force(self, u0, u1, a0, a1, dt):
        """sum_m r_m F_m(u_{n+1/2}, du_n, a_{n+1/2,m}) (d entries)."""
        mid = [(u0[j] + u1[j]) * 0.5 for j in range(self.dofs)]
        du = [(u1[j] - u0[j]) / dt for j in range(self.dofs)]
        q = [0] * self.dofs
        for m, mu in enumerate(self.units):
            f = self.force(m, mid, du, (a0[m] + a1[m]) * 0.5)
            for j, rj in enumerate(mu["r"]):
                if rj != 0.0:
                    q[j] = q[j] + rj * f
        return q

    def rate(self, e, a):
        """da/dt = [(f + 1/2)/(tau_a k) + k (1/2 - f)/tau_d] (e - a), f = 1/2 tanh(b (e - a))."""
        diff = e - a
        f = ca.tanh(diff * self.b) * 0.5
        k = a * 1.5 + 0.5
        return ((f + 0.5) / (k * self.tau_a) + k * (-f + 0.5) / self.tau_d) * diff

    def midpoint_residual(self, dt, a0, a1, e):
        """(a_{n+1} - a_n)/dt - da/dt(e_n, (a_n + a_{n+1})/2)."""
        return (a1 - a0) / dt - self.rate(e, (a0 + a1) * 0.5)


class MuscleNlp:
    """The physical muscle-driven NLP as CasADi expressions of x (unscaled)."""

    def __init__(self, model, muscles, criterion, u0):
        self.skeleton = sk = Nlp(model, "min_effort", u0)
        n, d, mm = model.intervals, model.dofs, len(muscles)
        self.dt = dt = sk.dt
        self.n, self.d, self.mm = n, d, mm
        a = ca.SX.sym("a", (n + 1) * mm)
        e = ca.SX.sym("e", n * mm)
        self.x = ca.vertcat(sk.x, a, e)
        self.nx = self.x.shape[0]
        U = [[float(v) for v in u0]] + [[sk.x[d * k + j] for j in range(d)] for k in range(n)]
        T = [[sk.x[d * n + d * k + j] for j in range(d)] for k in range(n)]
        A = [[a[k * mm + m] for m in range(mm)] for k in range(n + 1)]
        E = [[e[k * mm + m] for m in range(mm)] for k in range(n)]
        torque, activation = [], []
        for k in range(n):
            q = muscles.interval_net_force(U[k], U[k + 1], A[k], A[k + 1], dt)
            torque += [T[k][j] - q[j] for j in range(d)]
            activation += [muscles.midpoint_residual(dt, A[k][m], A[k + 1][m], E[k][m])
                           for m in range(mm)]
        initial = [A[0][m] - E[0][m] for m in range(mm)]
        self.g = ca.vertcat(sk.g, *torque, *activation, *initial)
        self.base_rows = sk.g.shape[0]
        rows = self.g.shape[0]
        self.g_lower = np.concatenate([sk.g_lower, np.zeros(rows - self.base_rows)])
        self.g_upper = np.concatenate([sk.g_upper, np.zeros(rows - self.base_rows)])
        inf = [math.inf] * (d * n)
        self.x_lower = np.concatenate([sk.x_lower[:d * n], -np.array(inf),
                                       np.full((2 * n + 1) * mm, 0.0)])
        self.x_upper = np.concatenate([sk.x_upper[:d * n], np.array(inf),
                                       np.full((2 * n + 1) * mm, 0.0)])
        alo, ahi = muscles.a_bounds
        elo, ehi = muscles.e_bounds
        i0 = 2 * d * n
        self.x_lower[i0:i0 + (n + 1) * mm] = alo
        self.x_upper[i0:i0 + (n + 1) * mm] = ahi
        self.x_lower[i0 + (n + 1) * mm:] = elo
        self.x_upper[i0 + (n + 1) * mm:] = ehi
        if criterion == "min_excitation":
            self.J = dt * sum(E[k][m] ** 2 for k in range(n) for m in range(mm))
        elif criterion == "min_activation":
            self.J = dt * sum(((A[k][m] + A[k + 1][m]) * 0.5) ** 2
                              for k in range(n) for m in range(mm))
        else:
            raise SystemExit(f"peer: criterion {criterion}: expected one of {CRITERIA}")
        self.groups = ([(0, self.base_rows, "skeleton"), (self.base_rows, n * d, "torque"),
                        (self.base_rows + n * d, n * mm, "activation"),
                        (self.base_rows + n * (d + mm), mm, "initial_activation")])
        self.a0 = min(max(GUESS_ACTIVATION, alo, elo), ahi, ehi)


def scaling(nlp, guess):
    """(x_0, s_f, s_r, d, tau_ref) of the muscle NLP from the start (see the module doc)."""
    sk, n, d, mm = nlp.skeleton, nlp.n, nlp.d, nlp.mm
    bare = {"u": guess["u"], "tau": [[0.0] * d for _ in range(n)]}
    _, _, sr_base, _, tau_ref = skeleton_scaling(sk, bare)
    u = np.concatenate([np.asarray(v, dtype=float) for v in guess["u"][1:]])
    x0 = np.concatenate([u, np.zeros(d * n), np.full((2 * n + 1) * mm, nlp.a0)])
    g_of = ca.Function("g_of", [nlp.x], [nlp.g, nlp.J, ca.gradient(nlp.J, nlp.x)])
    # The torque rows at tau = 0 are -sum_m r_m F_m: tau_0 makes them hold.
    g_bare = np.asarray(g_of(x0)[0]).ravel()
    x0[d * n:2 * d * n] = -g_bare[nlp.base_rows:nlp.base_rows + d * n]
    _, j0, grad = g_of(x0)
    j0, grad = float(j0), np.asarray(grad).ravel()
    units = np.ones(nlp.nx)
    units[d * n:2 * d * n] = tau_ref
    f_ref = max(abs(j0), float(np.max(np.abs(grad) * units)))
    s_f = 1.0 / f_ref if math.isfinite(f_ref) and f_ref > 1e-300 else 1.0
    s_r = np.concatenate([sr_base, np.full(n * d, 1.0 / tau_ref), np.full(n * mm, nlp.dt),
                          np.ones(mm)])
    return x0, s_f, s_r, np.ones(nlp.nx), tau_ref


def group_gaps(nlp, dump, g0):
    """The largest |g~_r(x~_0)| difference and relative difference per row group (the
    skeleton's rows together)."""
    gd = np.array(dump["g0"])
    out = {}
    for first, count, kind in nlp.groups:
        a, b = g0[first:first + count], gd[first:first + count]
        out[kind] = [float(np.max(np.abs(a - b), initial=0.0)),
                     float(np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-300), initial=0.0)
                           if np.any(b != 0.0) else np.max(np.abs(a - b), initial=0.0))]
    return out


def dmocc_optimum(nlp, folder, fg, sf, sr):
    """dmocc's optimum (DIR/solution.json, when the folder has one) in the peer's rows: the
    largest |g~_r| per row group there (the muscle rows vanish at the start, here each
    balances terms of their own size: (a_{n+1} - a_n)/dt against da/dt, tau_n against
    sum_m r_m F_m) and the peer's J there against dmocc's objective."""
    path = os.path.join(folder, "solution.json")
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        s = json.load(f)
    if "a" not in s or int(s["N"]) != nlp.n:
        return {}
    x = np.concatenate([np.ravel(s["u"][1:]), np.ravel(s["tau"]), np.ravel(s["a"]),
                        np.ravel(s["e"])]).astype(float)
    f, g = fg(x)
    g = np.asarray(g).ravel()
    lo, hi = nlp.g_lower * sr, nlp.g_upper * sr
    viol = np.maximum(np.maximum(lo - g, g - hi), 0.0)
    out = {kind: float(np.max(viol[first:first + count], initial=0.0))
           for first, count, kind in nlp.groups}
    return {"dmocc_optimum_rows": out,
            "dmocc_optimum_j_rel": abs(float(f) / sf - s["objective"]) / abs(s["objective"])}


def solve(scenario, criterion, folder):
    """Builds, checks and solves; returns a dict of results."""
    files = {}
    for name in ("guess.json", "nlp_start.json"):
        path = os.path.join(folder, name)
        if not os.path.exists(path):
            raise SystemExit(f"peer: {path} is missing: run `dmocc solve {scenario} --criterion "
                             f"{criterion} --starts 1 --write-guess --write-nlp --out {folder}`")
        with open(path) as f:
            files[name] = json.load(f)
    guess, dump = files["guess.json"], files["nlp_start.json"]
    if "muscles" not in dump or dump["muscles"]["criterion"] != criterion:
        raise SystemExit(f"peer: {folder}/nlp_start.json is not the muscle NLP of {criterion} "
                         f"(it holds {dump.get('muscles', {}).get('criterion', 'a torque-driven NLP')})")
    t0 = time.perf_counter()
    model = Model(scenario, muscles=True)
    model.intervals = int(guess["N"])
    muscles = Muscles(model)
    nlp = MuscleNlp(model, muscles, criterion, guess["u"][0])
    x_start, sf, sr, d, tau_ref = scaling(nlp, guess)
    xs = ca.SX.sym("xs", nlp.nx)
    x_of = ca.Function("x_of", [nlp.x], [nlp.J, nlp.g])
    J, g = x_of(xs)
    f = sf * J
    gs = ca.DM(sr) * g
    solver = ipopt_solver(xs, f, gs, dump)
    build_seconds = time.perf_counter() - t0
    x0 = d * x_start
    fg = ca.Function("fg", [xs], [f, gs])
    checks = start_checks(nlp, dump, fg, x0)
    checks["scaling_gap"] = scaling_gap(dump, x0, sf, sr, d, tau_ref)
    checks["g0_groups"] = group_gaps(nlp, dump, np.asarray(fg(x0)[1]).ravel())
    checks.update(dmocc_optimum(nlp, folder, fg, sf, sr))
    return run_solver(solver, (xs, J), x0, (nlp, d, sr),
                      (scenario, criterion, model.intervals, build_seconds), checks)


if __name__ == "__main__":
    peer_main(solve, __doc__)
