#!/bin/bash
# One shard of a tirelab study (a task of the array submit.sh starts).
#SBATCH --job-name=tirelab-shard
#SBATCH --cpus-per-task=2
#SBATCH --mem=1G
#SBATCH --time=01:00:00
#SBATCH --requeue
# --requeue: a task requeued after a node failure reruns the same command, and tirelab skips the
# items its shard journal already holds.
set -euo pipefail
study=${1:?study file}
out=${2:?output folder}
exec tirelab study "$study" --out "$out/shard-$SLURM_ARRAY_TASK_ID" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet
