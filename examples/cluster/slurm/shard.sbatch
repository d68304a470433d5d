#!/bin/bash
# One shard of a tirelab study or sensitivity analysis (a task of the array submit.sh starts):
#   shard.sbatch study|sensitivity STUDY OUT [FLAGS...]
#SBATCH --job-name=tirelab-shard
#SBATCH --cpus-per-task=2
#SBATCH --mem=1G
#SBATCH --time=01:00:00
#SBATCH --requeue
# --requeue: a task requeued after a node failure reruns the same command, and tirelab skips the
# items (study) or sample blocks (sensitivity) its shard journal already holds.
set -euo pipefail
cmd=${1:?study or sensitivity}
study=${2:?study file}
out=${3:?output folder}
shift 3
exec tirelab "$cmd" "$study" "$@" --out "$out/shard-$SLURM_ARRAY_TASK_ID" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet
