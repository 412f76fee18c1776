#!/bin/bash
# Merge the shards of deploy/slurm/sweep.sbatch once every array task has
# succeeded:
#
#   jid=$(sbatch --parsable --array=0-15 deploy/slurm/sweep.sbatch scenarios/test3.toml 1000)
#   sbatch --dependency=afterok:$jid deploy/slurm/merge.sbatch scenarios/test3.toml
#
# Argument: SCENARIO (names the output folder, as in sweep.sbatch).
#SBATCH --job-name=safecell-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=00:15:00
#SBATCH --output=slurm-%j-merge.out

set -euo pipefail

if [[ $# -lt 1 ]]; then
    echo "usage: sbatch --dependency=afterok:JOBID $0 SCENARIO" >&2
    exit 2
fi
safecell=${SAFECELL:-./target/release/safecell}
stem=$(basename "$1" .toml)
out=${SWEEP_OUT:-out/sweep/$stem}

# merge checks that every shard 0..N-1 is there exactly once.
"$safecell" merge "$out"/shard-* --out "$out/all"
