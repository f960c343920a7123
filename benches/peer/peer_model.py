"""A dmocc scenario file's tree of rigid bodies in the director formulation, in CasADi SX.

The same model as dmocc's src/mechanics (mod.rs, shape.rs, body.rs, kinematics.rs,
system.rs), read from the scenario TOML with tomllib:
- each body from its shape and density or mass: mass m, centre of mass c (geometry frame),
  principal values of the Euler tensor E = 1/2 tr(J) I - J (the shapes' inertia tensors are
  diagonal in the geometry frame, so the principal axes are the geometry axes, A = I);
- q_k = (phi_k, d1_k, d2_k, d3_k), M_k = diag(m I3, E_1 I3, E_2 I3, E_3 I3),
  V(q) = -sum_k m_k g . phi_k (grad V constant);
- q = F(u) along the tree, parents before children (joints sorted by depth, then index):
  x_J = o_p + R_p s_p, R_k = R_p R_rel(u_J), o_k = x_J - R_k s_k, phi_k = o_k + R_k c_k,
  d_I = R_k e_I; R_rel = Rot(a, u) (revolute), Rot(a_1, u_1) Rot(a_2, u_2) (universal),
  I (fixed), with Rot(a, t) = I + sin t [a]x + (1 - cos t) [a]x^2;
- joint springs and dampers per degree of freedom (stiffness, damping, rest_deg).

Spherical and free joints and given mass properties are not modelled (no raced scenario
has them): they stop with a message. The skeleton of a muscle-driven scenario is read the
same way (`Model(path, muscles=True)`); its muscles are muscle_casadi.py's.
"""
import math
import tomllib

import casadi as ca
import numpy as np


def shape_properties(shape, density, mass):
    """(mass, centre of mass, diagonal inertia, distal end) of a shape (shape.rs)."""
    kind = shape["type"]
    if kind == "cylinder":
        l, r = shape["length"], shape["radius"]
        volume = math.pi * r * r * l
    elif kind == "cone":
        l, r = shape["length"], shape["radius"]
        volume = math.pi * r * r * l / 3.0
    elif kind == "box":
        a, b, c = shape["size"]
        volume = a * b * c
    elif kind == "sphere":
        r = shape["radius"]
        volume = 4.0 / 3.0 * math.pi * r**3
    else:
        raise SystemExit(f"peer: shape type {kind!r} is not modelled")
    m = density * volume if density is not None else mass
    if kind == "cylinder":
        jp = m * (3.0 * r * r + l * l) / 12.0
        return m, [0.0, l / 2.0, 0.0], [jp, m * r * r / 2.0, jp], [0.0, l, 0.0]
    if kind == "cone":
        jp = 3.0 * m * r * r / 20.0 + 3.0 * m * l * l / 80.0
        c = 0.75 * l if shape.get("apex_first", False) else 0.25 * l
        return m, [0.0, c, 0.0], [jp, 0.3 * m * r * r, jp], [0.0, l, 0.0]
    if kind == "box":
        return (m, [0.0, b / 2.0, 0.0],
                [m * (b * b + c * c) / 12.0, m * (a * a + c * c) / 12.0,
                 m * (a * a + b * b) / 12.0], [0.0, b, 0.0])
    return m, [0.0, 0.0, 0.0], [0.4 * m * r * r] * 3, [0.0, r, 0.0]


def rotation(axis, t):
    """Rot(a, t) = I + sin t [a]x + (1 - cos t) [a]x^2 with exact structural zeros."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    k2 = k @ k
    s, c1 = ca.sin(t), 1 - ca.cos(t)
    rows = []
    for i in range(3):
        row = []
        for j in range(3):
            e = 1.0 if i == j else 0.0
            if k[i, j] != 0.0:
                e = e + k[i, j] * s
            if k2[i, j] != 0.0:
                e = e + k2[i, j] * c1
            row.append(e)
        rows.append(row)
    return rows


def dot(xs, ys):
    """sum x * y over pairs (SX or floats), skipping exact zeros."""
    acc = 0.0
    for x, y in zip(xs, ys):
        if isinstance(x, float) and x == 0.0 or isinstance(y, float) and y == 0.0:
            continue
        acc = acc + x * y
    return acc


def matmul(a, b):
    """3x3 times 3x3 (nested lists of SX or floats), skipping exact zeros."""
    return [[dot(a[i], [b[k][j] for k in range(3)]) for j in range(3)] for i in range(3)]


def matvec(a, v):
    """3x3 times a vector, skipping exact zeros."""
    return [dot(a[i], v) for i in range(3)]


class Model:
    """The scenario's system and problem data (SI units, radians)."""

    def __init__(self, path, muscles=False):
        """`muscles`: the caller models the scenario's [[muscles]] itself (muscle_casadi.py);
        otherwise a muscle-driven scenario stops with a message."""
        with open(path, "rb") as f:
            self.spec = spec = tomllib.load(f)
        if spec.get("muscles") and not muscles:
            raise SystemExit(f"peer: {path}: muscle-driven scenarios are modelled by muscle_casadi.py")
        self.gravity = np.array(spec.get("gravity", [0.0, 0.0, -9.81]), dtype=float)
        self.bodies = []
        for b in spec["bodies"]:
            m, com, inertia, distal = shape_properties(b["shape"], b.get("density"), b.get("mass"))
            j1, j2, j3 = inertia
            half = 0.5 * (j1 + j2 + j3)
            euler = [max(half - j1, 0.0), max(half - j2, 0.0), max(half - j3, 0.0)]
            self.bodies.append({"name": b["name"], "mass": m, "com": np.array(com),
                                "euler": euler, "distal": np.array(distal)})
        self.index = {b["name"]: k for k, b in enumerate(self.bodies)}
        self._joints(spec)
        self._problem(spec)

    def _joints(self, spec):
        self.joints = []
        offset = 0
        ctrl = spec.get("controls", {}).get("torque_bounds")
        default_tau = tuple(ctrl) if ctrl is not None else (-math.inf, math.inf)
        self.joint_bounds, self.torque_bounds, self.u_initial = [], [], []
        self.stiffness, self.damping, self.rest = [], [], []
        self.rotational = []
        for j in spec["joints"]:
            kind = j["type"]
            dofs = {"revolute": 1, "universal": 2, "fixed": 0}.get(kind)
            if dofs is None:
                raise SystemExit(f"peer: joint type {kind!r} is not modelled")
            parent = None if j["parent"] == "base" else self.index[j["parent"]]
            child = self.index[j["child"]]
            if "parent_point" in j:
                sp = np.array(j["parent_point"], dtype=float)
            elif parent is None:
                sp = np.zeros(3)
            else:
                sp = self.bodies[parent]["distal"]
            sc = np.array(j.get("child_point", [0.0, 0.0, 0.0]), dtype=float)
            self.joints.append({"name": j["name"], "kind": kind, "parent": parent, "child": child,
                                "axis": j.get("axis"), "second_axis": j.get("second_axis"),
                                "sp": sp, "sc": sc, "offset": offset, "dofs": dofs})
            offset += dofs
            self.joint_bounds += [tuple(math.radians(v) for v in b)
                                  for b in self._list(j.get("bounds_deg"), dofs, pair=True,
                                                      default=(-math.inf, math.inf))]
            self.torque_bounds += [tuple(b) for b in self._list(j.get("torque_bounds"), dofs,
                                                                pair=True, default=default_tau)]
            self.u_initial += [math.radians(v) for v in self._list(j.get("initial_deg"), dofs, default=0.0)]
            self.stiffness += self._list(j.get("stiffness"), dofs, default=0.0)
            self.damping += self._list(j.get("damping"), dofs, default=0.0)
            self.rest += [math.radians(v) for v in self._list(j.get("rest_deg"), dofs, default=0.0)]
            self.rotational += [True] * dofs
        self.dofs = offset
        joint_of_body = {j["child"]: i for i, j in enumerate(self.joints)}

        def depth(i):
            d, p = 1, self.joints[i]["parent"]
            while p is not None:
                d += 1
                p = self.joints[joint_of_body[p]]["parent"]
            return d

        self.order = sorted(range(len(self.joints)), key=lambda i: (depth(i), i))
        self.joint_of_body = joint_of_body

    @staticmethod
    def _list(value, dofs, pair=False, default=None):
        """One value per degree of freedom from a PerDof field."""
        if value is None:
            return [default] * dofs
        if pair:
            if len(value) == 2 and not isinstance(value[0], list):
                return [value] * dofs if dofs == 1 else [value]
            return list(value)
        if not isinstance(value, list):
            return [value]
        return list(value)

    def _problem(self, spec):
        t = spec["time"]
        self.duration = float(t["duration"])
        self.intervals = int(t["intervals"])
        step = t.get("max_step_deg")
        self.max_step = None if step == "off" else math.radians(30.0 if step is None else step)
        b = spec.get("boundary", {})
        if b.get("initial_free"):
            raise SystemExit("peer: a free u_0 is not modelled")
        self.momenta = []
        for key in ("initial_momentum", "final_momentum"):
            v = b.get(key, "rest")
            self.momenta.append(None if v == "free" else [0.0] * self.dofs if v == "rest" else list(v))
        targets = spec.get("targets") or ([spec["target"]] if "target" in spec else [])
        self.targets = []
        for tg in targets:
            if "position" not in tg:
                raise SystemExit("peer: only body-point targets are modelled")
            k = self.index[tg["body"]]
            point = np.array(tg["point"], dtype=float) if "point" in tg else self.bodies[k]["distal"]
            self.targets.append((k, point, np.array(tg["position"], dtype=float)))
        if spec.get("path_constraints"):
            raise SystemExit("peer: path constraints are not modelled")
        c = spec.get("criterion", {})
        if "jerk_body" in c:
            k = self.index[c["jerk_body"]]
            p = np.array(c["jerk_point"], dtype=float) if "jerk_point" in c else self.bodies[k]["distal"]
            self.jerk_point = (k, p)
        elif self.targets:
            self.jerk_point = self.targets[0][:2]
        else:
            self.jerk_point = None

    def mass_diagonal(self):
        """The diagonal of M (12 per body)."""
        out = []
        for b in self.bodies:
            out += [b["mass"]] * 3 + [b["euler"][0]] * 3 + [b["euler"][1]] * 3 + [b["euler"][2]] * 3
        return np.array(out)

    def potential_gradient(self):
        """grad V: -m_k g on phi_k, zero on the directors."""
        g = np.zeros(12 * len(self.bodies))
        for k, b in enumerate(self.bodies):
            g[12 * k:12 * k + 3] = -b["mass"] * self.gravity
        return g

    def frames(self, u):
        """(R_k, o_k) of every body's geometry frame at u (nested lists of SX)."""
        nb = len(self.bodies)
        eye = [[1.0 if i == j else 0.0 for j in range(3)] for i in range(3)]
        rot, origin = [None] * nb, [None] * nb
        for ji in self.order:
            j = self.joints[ji]
            if j["parent"] is None:
                r_p, o_p = eye, [0.0, 0.0, 0.0]
            else:
                r_p, o_p = rot[j["parent"]], origin[j["parent"]]
            rp_s = matvec(r_p, list(j["sp"]))
            x_j = [o_p[i] + rp_s[i] for i in range(3)]
            o = j["offset"]
            if j["kind"] == "revolute":
                r_rel = rotation(j["axis"], u[o])
            elif j["kind"] == "universal":
                r_rel = matmul(rotation(j["axis"], u[o]), rotation(j["second_axis"], u[o + 1]))
            else:
                r_rel = eye
            r_k = matmul(r_p, r_rel)
            rk_s = matvec(r_k, list(j["sc"]))
            rot[j["child"]] = r_k
            origin[j["child"]] = [x_j[i] - rk_s[i] for i in range(3)]
        return rot, origin

    def configuration(self, u):
        """q = F(u) as an SX column (12 per body)."""
        rot, origin = self.frames(u)
        q = []
        for k, b in enumerate(self.bodies):
            rc = matvec(rot[k], list(b["com"]))
            q += [origin[k][i] + rc[i] for i in range(3)]
            for col in range(3):
                q += [rot[k][i][col] for i in range(3)]
        return ca.vertcat(*q)

    def point(self, q, body, point):
        """x = phi_k + X_I d_I^k with X = point - c_k (A = I)."""
        x = np.asarray(point, dtype=float) - self.bodies[body]["com"]
        o = 12 * body
        out = q[o:o + 3]
        for i in range(3):
            if x[i] != 0.0:
                out = out + x[i] * q[o + 3 + 3 * i:o + 6 + 3 * i]
        return out

    def rotating_bodies(self):
        """Bodies with a non-fixed joint on their path to the base (rotation_steps.rs)."""
        out = []
        for k in range(len(self.bodies)):
            b = k
            while True:
                j = self.joints[self.joint_of_body[b]]
                if j["kind"] != "fixed":
                    out.append(k)
                    break
                if j["parent"] is None:
                    break
                b = j["parent"]
        return out
