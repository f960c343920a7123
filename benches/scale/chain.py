#!/usr/bin/env python3
"""Writes a planar chain of NB equal links (revolute joints about x) as a dmocc scenario.

The chain hangs from the base along +y and swings its tip to a reachable target under
gravity; used by benches/scale/run.sh to measure memory and time against the number of
bodies.  Usage: chain.py NB N > chain.toml
"""
import math
import sys

nb = int(sys.argv[1])
n = int(sys.argv[2]) if len(sys.argv) > 2 else 50
length = 1.0 / nb
print(f'name = "chain_{nb}"')
print(f'description = "Planar chain of {nb} links swinging its tip to a target."')
print("gravity = [0.0, 0.0, -9.81]")
for k in range(nb):
    print("\n[[bodies]]")
    print(f'name = "link{k}"')
    print(f"shape = {{ type = \"cylinder\", length = {length:.6f}, radius = {0.2 * length:.6f} }}")
    print("density = 1000.0")
for k in range(nb):
    print("\n[[joints]]")
    print(f'name = "j{k}"')
    print('type = "revolute"')
    print(f'parent = "{"base" if k == 0 else f"link{k - 1}"}"')
    print(f'child = "link{k}"')
    print("axis = [1.0, 0.0, 0.0]")
    print("bounds_deg = [-120.0, 120.0]")
# Final posture: every joint bent by the same angle a, total bend 90 deg.
a = math.radians(90.0) / nb
y = sum(length * math.cos(a * (k + 1)) for k in range(nb))
z = sum(length * math.sin(a * (k + 1)) for k in range(nb))
print("\n[controls]\ntorque_bounds = [-50.0, 50.0]")
print(f"\n[time]\nduration = 1.0\nintervals = {n}")
print('\n[boundary]\ninitial_momentum = "rest"\nfinal_momentum = "rest"')
print(f'\n[target]\nbody = "link{nb - 1}"\nposition = [0.0, {y:.9f}, {z:.9f}]')
print('\n[criterion]\nname = "min_effort"')
print("\n[solver]\ntol = 1e-8\nmax_iter = 3000\nstarts = 1")
