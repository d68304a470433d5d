#!/bin/bash
# Run a tirelab study as a Slurm job array of N shards, then merge it once every shard succeeded.
#   examples/cluster/slurm/submit.sh studies/chapter5.toml 7 [OUT]
# Run from the repository (or any folder holding the study file): the tasks start there too.
set -euo pipefail
study=${1:?usage: submit.sh STUDY.toml N [OUT]}
n=${2:?usage: submit.sh STUDY.toml N [OUT]}
out=${3:-results/$(basename "$study" .toml)}
here=$(dirname "$0")
mkdir -p "$out/logs"
# Tasks 0..N-1: tirelab reads SLURM_ARRAY_TASK_ID / _MIN / _COUNT itself (1-based arrays work too).
shards=$(sbatch --parsable --array=0-$((n - 1)) --output="$out/logs/shard-%a.out" \
    "$here/shard.sbatch" "$study" "$out")
# afterok on an array job waits for every one of its tasks to end with exit code 0.
sbatch --dependency=afterok:"${shards%%;*}" --output="$out/logs/merge.out" \
    "$here/merge.sbatch" "$out"
echo "submitted shards $shards (array 0-$((n - 1))) and their merge into $out/merged"
