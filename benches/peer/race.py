#!/usr/bin/env python3
"""dmocc against CasADi on any scenario tree, alternating, on the same machine.

    python3 benches/peer/race.py [--cases index_finger:50,100,200,400 two_link_arm five_finger_hand
                                          index_finger_muscles:50,100,200,400]
                                 [--criteria min_effort,min_jerk,min_excitation] [--repeat 1]
                                 [--linear-solvers mumps,dmocc]

A case is a scenario name in scenarios/ (or a path), optionally with grids after a colon
(default: the file's N). A scenario with [[muscles]] is raced with the muscle criteria
(min_excitation, min_activation) against muscle_casadi.py, any other with the torque
criteria against dmocc_casadi.py; --criteria lists either kind (each case takes those of
its kind; default: all of its kind). For each case, N and criterion:
1. `target/release/dmocc solve SCENARIO --criterion C [--intervals N] --starts 1
   --write-guess --write-nlp --out DIR --quiet` writes the start (guess.json) and the
   scaled NLP at the start (nlp_start.json; not timed);
2. the timed runs alternate (the order flips from run to run): dmocc
   (`dmocc solve ... --starts 1 --jobs 1 --out DIR/run --quiet`; its solve_seconds from
   solution.json, the IpoptSolve calls with callbacks, and the process wall time), and the
   CasADi model (dmocc_casadi.py or muscle_casadi.py in its own process: the solver call,
   the graph construction with nlpsol as "build", and the process wall time).
Build dmocc first with `cargo build --release`.

The table proves that the two solve the same problem: the objectives at the optimum and
their relative difference (target 1e-8), and at the start the largest relative difference
of the peer's own scaling factors and scaled start from dmocc's, the largest difference of
the scaled rows g~(x~_0) (target 1e-12) and of the scaled objective f~(x~_0), with every
bound equal. The CasADi side lives in a virtual environment this script creates on first use
(benches/peer/.venv: python3 -m venv, pip install casadi numpy).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
VENV = os.path.join(HERE, ".venv")
PY = os.path.join(VENV, "bin", "python")
DMOCC = os.path.join(ROOT, "target", "release", "dmocc")
CRITERIA = ["min_effort", "min_torque_change", "min_kinetic_energy", "min_jerk"]
MUSCLE_CRITERIA = ["min_excitation", "min_activation"]
CASES = ["index_finger:50,100,200,400", "two_link_arm", "five_finger_hand",
         "index_finger_muscles:50,100,200,400"]


def ensure_venv():
    """Creates the virtual environment with casadi when it is missing."""
    if os.path.exists(PY):
        r = subprocess.run([PY, "-c", "import casadi"], capture_output=True)
        if r.returncode == 0:
            return
    subprocess.run([sys.executable, "-m", "venv", VENV], check=True)
    subprocess.run([PY, "-m", "pip", "install", "-q", "casadi", "numpy"], check=True)


def scenario_path(name):
    """scenarios/NAME.toml, or the path itself."""
    if os.path.exists(name):
        return name
    return os.path.join(ROOT, "scenarios", f"{name}.toml")


def has_muscles(scenario):
    """Whether the scenario file has [[muscles]] (a muscle-driven problem)."""
    import tomllib
    with open(scenario, "rb") as f:
        return bool(tomllib.load(f).get("muscles"))


def case_criteria(scenario, requested):
    """The criteria of `requested` (None: all) that the scenario's kind takes."""
    kind = MUSCLE_CRITERIA if has_muscles(scenario) else CRITERIA
    if requested is None:
        return kind
    return [c for c in requested if c in kind]


def dmocc_args(scenario, criterion, n, out, linear_solver="mumps"):
    args = [DMOCC, "solve", scenario, "--criterion", criterion, "--starts", "1",
            "--out", out, "--quiet", "--linear-solver", linear_solver]
    return args + (["--intervals", str(n)] if n else [])


def prepare(scenario, criterion, n, out):
    """Writes guess.json and nlp_start.json (untimed)."""
    subprocess.run(dmocc_args(scenario, criterion, n, out) + ["--write-guess", "--write-nlp"],
                   check=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    for f in ("guess.json", "nlp_start.json"):
        if not os.path.exists(os.path.join(out, f)):
            raise SystemExit(f"dmocc wrote no {f} for {scenario} {criterion} N={n}")


def run_dmocc(scenario, criterion, n, out, linear_solver):
    """Runs dmocc; returns (solution dict, whole-process seconds)."""
    run = os.path.join(out, f"run_{linear_solver}")
    t0 = time.perf_counter()
    subprocess.run(dmocc_args(scenario, criterion, n, run, linear_solver)
                   + ["--jobs", "1", "--write-timings"],
                   check=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    with open(os.path.join(run, "solution.json")) as f:
        sol = json.load(f)
    with open(os.path.join(run, "timings.json")) as f:
        sol["callback_seconds"] = json.load(f)["callback_seconds"]
    return sol, wall


def run_casadi(scenario, criterion, out):
    """Runs the CasADi model (muscle_casadi.py for a muscle criterion); returns (result
    dict, whole-process seconds)."""
    script = "muscle_casadi.py" if criterion in MUSCLE_CRITERIA else "dmocc_casadi.py"
    t0 = time.perf_counter()
    r = subprocess.run([PY, os.path.join(HERE, script), scenario, criterion, out,
                        "--json"], check=False, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"CasADi failed on {scenario} {criterion}:\n{r.stderr}")
    return json.loads(r.stdout.strip().splitlines()[-1]), wall


def race_cell(scenario, criterion, n, out, repeat, turn, solvers):
    """The best of `repeat` alternating runs of dmocc (with each linear solver in
    `solvers`) and CasADi; returns ({solver: dmocc}, casadi, turn)."""
    prepare(scenario, criterion, n, out)
    best = {s: None for s in solvers}
    best_c = None
    for _ in range(repeat):
        runs = [("casadi", None)] + [("dmocc", s) for s in solvers]
        if turn % 2 == 0:
            runs.reverse()
        for who, solver in runs:
            if who == "casadi":
                c = run_casadi(scenario, criterion, out)
                if best_c is None or c[0]["solve_seconds"] < best_c[0]["solve_seconds"]:
                    best_c = c
            else:
                d = run_dmocc(scenario, criterion, n, out, solver)
                b = best[solver]
                if b is None or d[0]["solve_seconds"] < b[0]["solve_seconds"]:
                    best[solver] = d
        turn += 1
    with open(os.path.join(out, "nlp_start.json")) as f:
        dump = json.load(f)
    for d in best.values():
        d[0]["nonzeros"] = (dump["jacobian_nonzeros"], dump["hessian_nonzeros"])
    return best, best_c, turn


def print_solver_table(rows, solvers):
    """dmocc with each linear solver against MUMPS and CasADi: one line per cell."""
    head = " | ".join(f"{s}: status, it, solve [s]" for s in solvers)
    ratios = " | ".join(f"{s} / mumps | {s} / CasADi" for s in solvers if s != "mumps")
    print(f"\n| scenario | N | criterion | CasADi it, solve [s] | {head} | {ratios} "
          "| largest rel. diff of J |")
    print("|---" * (4 + len(solvers) + 2 * sum(s != "mumps" for s in solvers) + 1) + "|")
    for name, n, criterion, ds, (cs, _) in rows:
        cells = []
        for s in solvers:
            d = ds[s][0]
            status = "ok" if d["status"] == "Solve_Succeeded" else d["status"]
            cells.append(f"{status}, {d['iterations']}, {d['solve_seconds']:.3f}")
        rr = []
        for s in solvers:
            if s == "mumps":
                continue
            t = ds[s][0]["solve_seconds"]
            rr.append(f"{t / ds['mumps'][0]['solve_seconds']:.2f}" if "mumps" in ds else "-")
            rr.append(f"{t / cs['solve_seconds']:.2f}")
        js = [ds[s][0]["objective"] for s in solvers] + [cs["objective"]]
        rel = max(abs(a - b) / max(abs(a), abs(b), 1e-300) for a in js for b in js)
        print(f"| {name} | {n} | {criterion} | {cs['iterations']}, {cs['solve_seconds']:.3f} "
              f"| {' | '.join(cells)} | {' | '.join(rr)} | {rel:.1e} |")


def print_muscle_table(rows):
    """The muscle cases' row checks by group: at the start (nlp_start.json; the muscle rows
    vanish there) and at dmocc's optimum (the peer's rows there)."""
    muscle = [r for r in rows if "g0_groups" in r[4][0]]
    if not muscle:
        return
    kinds = ["skeleton", "torque", "activation", "initial_activation"]
    print("\nMuscle cases: the peer's scaled rows by group, |g~_peer - g~_dmocc| at the start "
          "(largest absolute) and the peer's largest scaled violation at dmocc's optimum; "
          "J rel. the peer's J there against dmocc's objective.\n")
    print("| scenario | N | criterion | " + " | ".join(f"start: {k}" for k in kinds) + " | "
          + " | ".join(f"optimum: {k}" for k in kinds) + " | optimum: J rel. |")
    print("|---" * (4 + 2 * len(kinds)) + "|")
    for name, n, criterion, _, (cs, _) in muscle:
        start = " | ".join(f"{cs['g0_groups'][k][0]:.1e}" for k in kinds)
        opt = cs.get("dmocc_optimum_rows", {})
        at = " | ".join(f"{opt[k]:.1e}" if k in opt else "-" for k in kinds)
        j = cs.get("dmocc_optimum_j_rel")
        print(f"| {name} | {n} | {criterion} | {start} | {at} | "
              f"{'-' if j is None else f'{j:.1e}'} |")


def print_table(rows, repeat, version, solver):
    print(f"dmocc (Debian Ipopt 3.11.9, linear solver {solver}) vs CasADi {version} (bundled Ipopt), "
          f"{os.cpu_count()} cores, one start, best of {repeat} run(s) per cell\n")
    print("| scenario | N | criterion | dmocc objective | CasADi objective | rel. diff "
          "| start: scaling rel. | start: g~ gap | start: f~ rel. | dmocc it | CasADi it | dmocc solve [s] "
          "| CasADi solve [s] | ratio dmocc/CasADi | dmocc callbacks [s] | CasADi callbacks [s] "
          "| dmocc process [s] | CasADi process [s] | CasADi build [s] "
          "| Jacobian nnz dmocc/CasADi | Hessian nnz dmocc/CasADi |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, n, criterion, dsolvers, (cs, cw) in rows:
        ds, dw = next(iter(dsolvers.values()))
        jd, jc = ds["objective"], cs["objective"]
        rel = abs(jd - jc) / max(abs(jd), abs(jc), 1e-300)
        flag = "" if rel <= 1e-8 else " (differ)"
        status_d = "" if ds["status"] == "Solve_Succeeded" else f" [{ds['status']}]"
        status_c = "" if cs["success"] else f" [{cs['status']}]"
        resolves = ds.get("scale_check", {}).get("resolves", 0)
        it_d = f"{ds['iterations']}" + (f" ({resolves} re-solve)" if resolves else "")
        bounds = "" if cs["bounds_gap"] == 0.0 else f" (bounds {cs['bounds_gap']:.0e})"
        print(f"| {name} | {n} | {criterion} | {jd:.10e}{status_d} | {jc:.10e}{status_c} "
              f"| {rel:.1e}{flag} | {cs['scaling_gap']:.1e} | {cs['g0_gap']:.1e}{bounds} | {cs['f0_rel']:.1e} "
              f"| {it_d} | {cs['iterations']} | {ds['solve_seconds']:.3f} "
              f"| {cs['solve_seconds']:.3f} | {ds['solve_seconds'] / cs['solve_seconds']:.2f} "
              f"| {ds['callback_seconds']:.3f} | {cs['callback_seconds']:.3f} "
              f"| {dw:.2f} | {cw:.2f} | {cs['build_seconds']:.2f} "
              f"| {ds['nonzeros'][0]}/{cs['jacobian_nonzeros']} "
              f"| {ds['nonzeros'][1]}/{cs['hessian_nonzeros']} |")
    print("\nSolve times: dmocc's solve_seconds (the IpoptSolve calls, callbacks included, "
          "re-solves with the solution's scales added) and CasADi's solver call (graph "
          "construction and nlpsol setup excluded: 'build'); callbacks: the part of each "
          "solve spent evaluating f, grad f, g, its Jacobian and the Hessian (dmocc's "
          "timings.json; CasADi's t_wall_nlp_* statistics), the rest is Ipopt; process times are whole "
          "subprocess wall times (dmocc: parsing, start, NLP set-up, solve, checks and "
          "quality section, writing files; CasADi: Python start, imports, TOML, graph "
          "construction, nlpsol, the start checks and the solve). start: scaling rel. is the "
          "largest relative difference of the peer's own scaling (x~_0, s_f, s_r, d, tau_ref, "
          "computed from the scenario and the start) from dmocc's; g~ gap the "
          "largest |g~_r(x~_0)| difference over the scaled rows, f~ rel. that of the scaled "
          "objective, against dmocc's nlp_start.json (every bound equal unless noted). nnz: "
          "the structural nonzeros each hands Ipopt (Jacobian of the rows; the Hessian's "
          "triangle).")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="+", default=CASES)
    ap.add_argument("--n", type=int, nargs="+",
                    help="the index finger on these grids (as --cases index_finger:N1,N2,..)")
    ap.add_argument("--criteria", default=None,
                    help="comma-separated; default: the torque criteria "
                    f"({','.join(CRITERIA)}) on torque-driven cases, the muscle criteria "
                    f"({','.join(MUSCLE_CRITERIA)}) on muscle-driven ones")
    ap.add_argument("--repeat", type=int, default=1, help="runs per cell (the best time is kept)")
    ap.add_argument("--linear-solvers", default="mumps",
                    help="dmocc's linear solvers to race, e.g. mumps,dmocc (the first one "
                    "fills the main table; with more than one, a second table compares them)")
    a = ap.parse_args()
    solvers = list(dict.fromkeys(a.linear_solvers.split(",")))
    requested = a.criteria.split(",") if a.criteria else None
    if requested and any(c not in CRITERIA + MUSCLE_CRITERIA for c in requested):
        raise SystemExit(f"--criteria: {a.criteria!r}: expected names among "
                         f"{', '.join(CRITERIA + MUSCLE_CRITERIA)}")
    if any(s not in ("mumps", "dmocc") for s in solvers):
        raise SystemExit(f"--linear-solvers: {a.linear_solvers!r}: expected mumps, dmocc or both")
    if a.n:
        a.cases = ["index_finger:" + ",".join(str(n) for n in a.n)]
    if not os.path.exists(DMOCC):
        raise SystemExit(f"{DMOCC} is missing: run `cargo build --release` first")
    ensure_venv()
    rows, turn, version = [], 0, None
    with tempfile.TemporaryDirectory() as tmp:
        for case in a.cases:
            name, _, grids = case.partition(":")
            grid = [int(v) for v in grids.split(",")] if grids else [None]
            scenario = scenario_path(name)
            for criterion in case_criteria(scenario, requested):
                for n in grid:
                    out = os.path.join(tmp, f"{os.path.basename(name)}_{criterion}_{n}")
                    d, c, turn = race_cell(scenario, criterion, n, out, a.repeat, turn, solvers)
                    version = c[0]["casadi"]
                    rows.append((os.path.basename(name).removesuffix(".toml"), c[0]["N"],
                                 criterion, d, c))
                    print(f"  {name} {criterion} N={c[0]['N']} done", file=sys.stderr)
    if not rows:
        raise SystemExit("no case takes the criteria asked for")
    print_table(rows, a.repeat, version, solvers[0])
    if len(solvers) > 1:
        print_solver_table(rows, solvers)
    print_muscle_table(rows)


if __name__ == "__main__":
    main()
