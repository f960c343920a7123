#!/usr/bin/env bash
# Memory and time of dmocc against the number of bodies of a planar chain (chain.py):
# `dmocc check` (model, NLP structure, inverse kinematics of the target) at N = 10 for
# 10 .. 2000 bodies, and one-start solves of small chains at N = 10 and 50.
# Peak RSS from GNU time (%M). Run after `cargo build --release`:
#   bash benches/scale/run.sh [BODIES...]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin="$here/../../target/release/dmocc"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
bodies=${*:-10 50 100 200 300}
echo "| command | bodies | N | wall [s] | peak RSS [MiB] | result |"
echo "|---|---|---|---|---|---|"
for nb in $bodies; do
    python3 "$here/chain.py" "$nb" 10 > "$tmp/c.toml"
    /usr/bin/time -f "%e %M" -o "$tmp/t" "$bin" check "$tmp/c.toml" > "$tmp/out" 2>&1 || true
    read -r wall kb < "$tmp/t"
    echo "| check | $nb | 10 | $wall | $((kb / 1024)) | $(grep -o 'NLP: [0-9]* variables' "$tmp/out" || echo failed) |"
done
for spec in "10 10" "10 50" "20 50" "50 10" "100 10"; do
    set -- $spec
    python3 "$here/chain.py" "$1" "$2" > "$tmp/c.toml"
    timeout 300 /usr/bin/time -f "%e %M" -o "$tmp/t" "$bin" solve "$tmp/c.toml" --out "$tmp/o" -q > "$tmp/out" 2>&1 || true
    read -r wall kb < "$tmp/t" || { wall="timeout (300)"; kb=0; }
    res=$(grep -o 'Solve_[A-Za-z_]*\|iterations [0-9]*' "$tmp/out" | tr '\n' ' ' || true)
    echo "| solve | $1 | $2 | $wall | $((kb / 1024)) | ${res:-failed} |"
done
