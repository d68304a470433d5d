#!/bin/bash
# Run a tirelab study, or the sensitivity analysis of an optimisation study, as a Slurm job array
# of N shards, then merge it once every shard succeeded.
#   examples/cluster/slurm/submit.sh studies/chapter5.toml 7 [OUT]
#   examples/cluster/slurm/submit.sh studies/optimise-cubic-split.toml 8 OUT sensitivity --samples 1024
# Run from the repository (or any folder holding the study file): the tasks start there too.
set -euo pipefail
usage="usage: submit.sh STUDY.toml N [OUT [study|sensitivity [FLAGS...]]]"
study=${1:?$usage}
n=${2:?$usage}
out=${3:-results/$(basename "$study" .toml)}
cmd=${4:-study}
shift $(($# < 4 ? $# : 4))
case $cmd in
study | sensitivity) ;;
*) echo "$usage" >&2 && exit 2 ;;
esac
here=$(dirname "$0")
mkdir -p "$out/logs"
# Tasks 0..N-1: tirelab reads SLURM_ARRAY_TASK_ID / _MIN / _COUNT itself (1-based arrays work too).
# A sensitivity analysis shards its sample blocks (4 Sobol rows or one Morris trajectory each);
# every shard must get the same FLAGS (--samples, --seed...): the merge checks it.
shards=$(sbatch --parsable --array=0-$((n - 1)) --output="$out/logs/shard-%a.out" \
    "$here/shard.sbatch" "$cmd" "$study" "$out" "$@")
# afterok on an array job waits for every one of its tasks to end with exit code 0.
sbatch --dependency=afterok:"${shards%%;*}" --output="$out/logs/merge.out" \
    "$here/merge.sbatch" "$out"
echo "submitted $cmd shards $shards (array 0-$((n - 1))) and their merge into $out/merged"
