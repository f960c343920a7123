#!/bin/bash
# A dmocc sweep as a Slurm job array: one task per shard, all writing into one shared
# output folder. Each shard solves the points with index % N == I - 1, writes its rows to
# OUT/summary.shard-I-of-N.csv (never another shard's file) and, when it ends, rebuilds
# OUT/summary.csv from the point folders under a lock; a point being solved is locked, so
# a task restarted by Slurm never solves a point twice at once, and a rerun skips the
# points already solved.
#
#   sbatch --array=0-7 examples/slurm/sweep_array.sh
#   sbatch --dependency=afterany:<jobid> --wrap 'dmocc sweep --merge out/index_finger/sweep'
#
# The same lines run without Slurm, e.g. under GNU parallel (as the tests do):
#   parallel -j 4 SLURM_ARRAY_TASK_ID={} SLURM_ARRAY_TASK_COUNT=4 bash examples/slurm/sweep_array.sh ::: 0 1 2 3
#
# Settings (environment): DMOCC (the binary), SCENARIO, OUT, VARY (the --vary arguments).
#SBATCH --job-name=dmocc-sweep
#SBATCH --array=0-7
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=dmocc-sweep-%A_%a.log
set -euo pipefail

DMOCC=${DMOCC:-dmocc}
SCENARIO=${SCENARIO:-scenarios/index_finger.toml}
OUT=${OUT:-out/index_finger/sweep}
VARY=${VARY:---vary target.z=0.02:0.06:5 --vary T=0.5,1.0}

: "${SLURM_ARRAY_TASK_ID:?run under sbatch --array, or set SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT}"
: "${SLURM_ARRAY_TASK_COUNT:?set SLURM_ARRAY_TASK_COUNT (the number of array tasks)}"

# Exit status: that of dmocc sweep (0 when every point of the shard succeeded; see
# dmocc --help), so that Slurm marks a shard with failed points as failed.
# shellcheck disable=SC2086  # VARY is a list of arguments
exec "$DMOCC" sweep "$SCENARIO" $VARY --out "$OUT" --jobs 1 --quiet \
    --shard "$((SLURM_ARRAY_TASK_ID + 1))/$SLURM_ARRAY_TASK_COUNT"
