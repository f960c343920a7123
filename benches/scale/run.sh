#!/usr/bin/env bash
# Memory and time of dmocc against the number of bodies of a planar chain (chain.py):
# `dmocc check` (model, reduced NLP structure, inverse kinematics of the target) and
# one-start `dmocc solve` for 25 .. 200 bodies at N = 10 and 50, in the transcriptions
# TRANSCRIPTIONS names (`[solver] transcription = "reduced"`, `"redundant"`,
# `"multipliers"`). Peak RSS from GNU time (%M); a solve that exceeds TIMEOUT seconds
# (default 120) is reported as such. With `multipliers` among them, the multiplier NLP's
# size and build cost come first (Ipopt's own counts, max_iter = 0 and no multiplier
# estimate, so no factorisation).
# Run after `cargo build --release`:
#   bash benches/scale/run.sh                # the whole grid
#   BODIES="25 50" NS="10" TRANSCRIPTIONS=reduced bash benches/scale/run.sh
#   SOLVES=0 NS=50 TRANSCRIPTIONS=multipliers bash benches/scale/run.sh   # sizes only
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin="$here/../../target/release/dmocc"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
bodies=${BODIES:-25 50 100 200}
ns=${NS:-10 50}
transcriptions=${TRANSCRIPTIONS:-reduced redundant}
limit=${TIMEOUT:-120}
solves=${SOLVES:-1} # 0: the check and build rows only
scenario() { # bodies N transcription
    python3 "$here/chain.py" "$1" "$2" | sed "s/^starts = 1$/starts = 1\ntranscription = \"$3\"/"
}
echo "| command | transcription | bodies | N | wall [s] | peak RSS [MiB] | result |"
echo "|---|---|---|---|---|---|---|"
for n in $ns; do
    for nb in $bodies; do
        scenario "$nb" "$n" reduced > "$tmp/c.toml"
        /usr/bin/time -f "%e %M" -o "$tmp/t" "$bin" check "$tmp/c.toml" > "$tmp/out" 2>&1 || true
        read -r wall kb < <(tail -n 1 "$tmp/t") || { wall="?"; kb=0; }
        res=$(grep -o 'NLP: [0-9]* variables, [0-9]* constraints, [0-9]* Jacobian nonzeros' "$tmp/out" || head -c 300 "$tmp/out")
        echo "| check | (reduced NLP) | $nb | $n | $wall | $((kb / 1024)) | $res |"
    done
done
case " $transcriptions " in *" multipliers "*)
    for n in $ns; do
        for nb in $bodies; do
            scenario "$nb" "$n" multipliers | sed 's/^max_iter = 3000$/max_iter = 0\nprint_level = 5/; s/^\[solver\]$/[solver.options]\nconstr_mult_init_max = 0.0\n\n[solver]/' > "$tmp/c.toml"
            rm -rf "$tmp/o"
            /usr/bin/time -f "%e %M" -o "$tmp/t" "$bin" solve "$tmp/c.toml" --out "$tmp/o" > "$tmp/out" 2>&1 || true
            read -r wall kb < <(tail -n 1 "$tmp/t") || { wall="?"; kb=0; }
            count() { grep -m1 "$1" "$tmp/out" | grep -o '[0-9]*$' || echo "?"; }
            res="$(count 'Total number of variables') variables, $(count 'Total number of equality') + $(count 'Total number of inequality') constraints, $(count 'nonzeros in equality') + $(count 'nonzeros in inequality') Jacobian nonzeros, $(count 'nonzeros in Lagrangian') Hessian"
            echo "| build | (multiplier NLP) | $nb | $n | $wall | $((kb / 1024)) | $res |"
        done
    done
;; esac
[ "$solves" = 0 ] && transcriptions=""
for tr in $transcriptions; do
    for n in $ns; do
        for nb in $bodies; do
            scenario "$nb" "$n" "$tr" > "$tmp/c.toml"
            rm -rf "$tmp/o"
            set +e
            timeout -s INT -k 30 "$limit" /usr/bin/time -f "%e %M" -o "$tmp/t" "$bin" solve "$tmp/c.toml" --out "$tmp/o" -q > "$tmp/out" 2>&1
            rc=$?
            set -e
            read -r wall kb < <(tail -n 1 "$tmp/t") || { wall="?"; kb=0; }
            if [ -f "$tmp/o/solution.json" ]; then
                res=$(python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print(s['status'] + ', ' + str(s['iterations']) + ' iterations, J = %.6e' % s['objective'])" "$tmp/o/solution.json")
            else
                res="no solution (exit $rc): $(grep -m1 -o 'error: .\{0,160\}' "$tmp/out" || true)"
            fi
            [ "$rc" -eq 124 ] || [ "$rc" -eq 130 ] || [ "$rc" -eq 137 ] && res="stopped at ${limit} s; $res"
            echo "| solve | $tr | $nb | $n | $wall | $((kb / 1024)) | $res |"
        done
    done
done
