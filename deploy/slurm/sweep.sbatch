#!/bin/bash
# A safecell sweep as a Slurm job array: one array task per shard.
#
#   sbatch --array=0-15 deploy/slurm/sweep.sbatch scenarios/test3.toml 1000
#   # then, when every task has finished (or chain it, see merge.sbatch):
#   safecell merge out/sweep/test3/shard-* --out out/sweep/test3/all
#
# Arguments: SCENARIO RUNS [extra safecell sweep arguments, e.g. --vary ...].
# The shard count is the array size, so the same script serves any size.
# Run it from a checkout where `cargo build --release` has been done (or
# set SAFECELL to the binary); the output folder must be on a file system
# all nodes share.
#SBATCH --job-name=safecell-sweep
#SBATCH --cpus-per-task=8
#SBATCH --mem-per-cpu=512M
#SBATCH --time=02:00:00
#SBATCH --output=slurm-%A_%a.out

set -euo pipefail

if [[ $# -lt 2 ]]; then
    echo "usage: sbatch --array=0-(N-1) $0 SCENARIO RUNS [safecell sweep args...]" >&2
    exit 2
fi
: "${SLURM_ARRAY_TASK_ID:?run this script as a job array: sbatch --array=0-15 ...}"

scenario=$1
runs=$2
shift 2
safecell=${SAFECELL:-./target/release/safecell}
stem=$(basename "$scenario" .toml)
out=${SWEEP_OUT:-out/sweep/$stem}
shards=${SLURM_ARRAY_TASK_COUNT:?Slurm did not set SLURM_ARRAY_TASK_COUNT}
min=${SLURM_ARRAY_TASK_MIN:-0}
max=${SLURM_ARRAY_TASK_MAX:-$((min + shards - 1))}
# Shard I/N needs a contiguous array (--array=A-B, step 1, no list).
if [[ ${SLURM_ARRAY_TASK_STEP:-1} != 1 || $((max - min + 1)) != "$shards" ]]; then
    echo "error: use a contiguous array such as --array=0-15 (got $min-$max, $shards tasks, step ${SLURM_ARRAY_TASK_STEP:-1})" >&2
    exit 2
fi
# Arrays are usually 0-based; shift when --array starts elsewhere.
index=$((SLURM_ARRAY_TASK_ID - min))

"$safecell" sweep "$scenario" \
    --runs "$runs" \
    --seed "${SWEEP_SEED:-1}" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" \
    --shard "$index/$shards" \
    --out "$out/shard-$index" \
    --resume \
    --quiet \
    "$@"
