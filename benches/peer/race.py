#!/usr/bin/env python3
"""dmocc against CasADi on the index finger, alternating, on the same machine.

    python3 benches/peer/race.py --n 50 100 [--criteria min_effort,min_jerk] [--repeat 1]

For each criterion and N: runs `target/release/dmocc solve scenarios/index_finger.toml
--criterion C --intervals N --starts 1 --write-guess --out DIR --quiet` (build it first with
`cargo build --release`), reads DIR/solution.json (objective, iterations, solve_seconds)
and DIR/guess.json (dmocc's starting trajectory), and runs the CasADi model
(dmocc_casadi.py, in its own process) from the same guess; the order alternates from
run to run. Prints a markdown table: both objectives and their relative difference, both
iteration counts, both solve times (dmocc: solve_seconds, the IpoptSolve call; CasADi:
the solver call, without the graph construction), the ratio dmocc/CasADi, and the
whole-process wall times.

The CasADi side lives in a virtual environment this script creates on first use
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
SCENARIO = os.path.join(ROOT, "scenarios", "index_finger.toml")
CRITERIA = ["min_effort", "min_torque_change", "min_kinetic_energy", "min_jerk"]


def ensure_venv():
    """Creates the virtual environment with casadi when it is missing."""
    if os.path.exists(PY):
        r = subprocess.run([PY, "-c", "import casadi"], capture_output=True)
        if r.returncode == 0:
            return
    subprocess.run([sys.executable, "-m", "venv", VENV], check=True)
    subprocess.run([PY, "-m", "pip", "install", "-q", "casadi", "numpy"], check=True)


def run_dmocc(criterion, n, out):
    """Runs dmocc; returns (solution dict, whole-process seconds)."""
    t0 = time.perf_counter()
    subprocess.run(
        [DMOCC, "solve", SCENARIO, "--criterion", criterion, "--intervals", str(n),
         "--starts", "1", "--write-guess", "--out", out, "--quiet"],
        check=False, stdout=subprocess.DEVNULL,
    )
    wall = time.perf_counter() - t0
    with open(os.path.join(out, "solution.json")) as f:
        return json.load(f), wall


def run_casadi(guess, criterion):
    """Runs the CasADi model; returns (result dict, whole-process seconds)."""
    t0 = time.perf_counter()
    r = subprocess.run(
        [PY, os.path.join(HERE, "dmocc_casadi.py"), guess, criterion, "--json"],
        check=True, capture_output=True, text=True,
    )
    wall = time.perf_counter() - t0
    return json.loads(r.stdout.strip().splitlines()[-1]), wall


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, nargs="+", default=[50])
    ap.add_argument("--criteria", default=",".join(CRITERIA))
    ap.add_argument("--repeat", type=int, default=1, help="runs per cell (the best time is kept)")
    a = ap.parse_args()
    if not os.path.exists(DMOCC):
        raise SystemExit(f"{DMOCC} is missing: run `cargo build --release` first")
    ensure_venv()
    rows = []
    turn = 0
    version = None
    with tempfile.TemporaryDirectory() as tmp:
        for criterion in a.criteria.split(","):
            for n in a.n:
                out = os.path.join(tmp, f"{criterion}_{n}")
                best_d = best_c = None
                for _ in range(a.repeat):
                    # The guess must exist before CasADi runs: write it first when CasADi
                    # goes first (dmocc writes the same guess every time).
                    if turn % 2 == 1 and not os.path.exists(os.path.join(out, "guess.json")):
                        run_dmocc(criterion, n, out)
                    if turn % 2 == 0:
                        d = run_dmocc(criterion, n, out)
                        c = run_casadi(os.path.join(out, "guess.json"), criterion)
                    else:
                        c = run_casadi(os.path.join(out, "guess.json"), criterion)
                        d = run_dmocc(criterion, n, out)
                    turn += 1
                    if best_d is None or d[0]["solve_seconds"] < best_d[0]["solve_seconds"]:
                        best_d = d
                    if best_c is None or c[0]["solve_seconds"] < best_c[0]["solve_seconds"]:
                        best_c = c
                version = best_c[0]["casadi"]
                rows.append((criterion, n, best_d, best_c))
                print(f"  {criterion} N={n} done", file=sys.stderr)
    print(f"dmocc (Debian Ipopt 3.11.9, MUMPS) vs CasADi {version} (bundled Ipopt), "
          f"{os.cpu_count()} cores, best of {a.repeat} run(s) per cell\n")
    print("| criterion | N | dmocc objective | CasADi objective | rel. diff | dmocc it | CasADi it "
          "| dmocc solve [s] | CasADi solve [s] | ratio dmocc/CasADi | dmocc process [s] "
          "| CasADi process [s] | CasADi build [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for criterion, n, (ds, dw), (cs, cw) in rows:
        jd, jc = ds["objective"], cs["objective"]
        rel = abs(jd - jc) / max(abs(jd), abs(jc), 1e-300)
        flag = "" if rel <= 1e-6 else " (differ)"
        status_d = "" if ds["status"] == "Solve_Succeeded" else f" [{ds['status']}]"
        status_c = "" if cs["success"] else f" [{cs['status']}]"
        print(f"| {criterion} | {n} | {jd:.9e}{status_d} | {jc:.9e}{status_c} | {rel:.1e}{flag} "
              f"| {ds['iterations']} | {cs['iterations']} | {ds['solve_seconds']:.3f} "
              f"| {cs['solve_seconds']:.3f} | {ds['solve_seconds'] / cs['solve_seconds']:.2f} "
              f"| {dw:.2f} | {cw:.2f} | {cs['build_seconds']:.2f} |")
    print("\nSolve times: dmocc's solve_seconds (the IpoptSolve call, callbacks included) and "
          "CasADi's solver call (graph construction and nlpsol setup excluded, reported as "
          "'build'); process times are whole subprocess wall times (dmocc: parsing, guess, "
          "solve, checks, writing files; CasADi: Python start, import, build and solve).")


if __name__ == "__main__":
    main()
