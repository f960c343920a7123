#!/usr/bin/env bash
# Wall time of the finger's comparison with 8 starts per criterion, solved in this process
# (--jobs 1) and by two worker processes (--jobs 2), alternating in one run, with the load
# average before each. Every start is tried (--no-early-stop) unless EARLY=1.
# Run after `cargo build --release`:
#   bash benches/jobs/run.sh [REPEATS]     (default 2)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root="$here/../.."
bin="$root/target/release/dmocc"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
repeats=${1:-2}
early=(--no-early-stop)
[[ "${EARLY:-0}" == 1 ]] && early=()
echo "| run | jobs | load (1 min) before | wall [s] | starts tried per criterion |"
echo "|---|---|---|---|---|"
for r in $(seq 1 "$repeats"); do
    for jobs in 1 2; do
        load=$(cut -d' ' -f1 /proc/loadavg)
        rm -rf "$tmp/out"
        /usr/bin/time -f "%e" -o "$tmp/t" "$bin" compare "$root/scenarios/index_finger.toml" \
            --starts 8 --jobs "$jobs" "${early[@]}" --quiet --out "$tmp/out" > "$tmp/log" 2>&1 || true
        tried=$(grep -o 'starts [0-9]*/[0-9]*' "$tmp/log" | cut -d/ -f2 | tr '\n' ' ')
        echo "| $r | $jobs | $load | $(cat "$tmp/t") | $tried|"
    done
done
