#!/bin/bash
# Run a tirelab study, or the sensitivity analysis of an optimisation study, as a Slurm job array
# of N shards, then merge it once every shard succeeded.
#   examples/cluster/slurm/submit.sh [--wait] studies/chapter5.toml 7 [OUT]
#   examples/cluster/slurm/submit.sh [--wait] studies/optimise-cubic-split.toml 8 OUT sensitivity --samples 1024
# Run from the repository (or any folder holding the study file): the tasks start there too.
# --wait: stay until the merge has run, and exit 1 naming each failed shard with its log's last
# lines if any shard failed (the merge job is then cancelled, not left pending: the cluster needs
# DependencyParameters=kill_invalid_depend, see README.md).
set -euo pipefail
usage="usage: submit.sh [--wait] STUDY.toml N [OUT [study|sensitivity [FLAGS...]]]"
wait=false
if [ "${1:-}" = "--wait" ]; then
    wait=true
    shift
fi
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
shards=${shards%%;*}
# afterok on an array job waits for every one of its tasks to end with exit code 0.
merge=$(sbatch --parsable --dependency=afterok:"$shards" --output="$out/logs/merge.out" \
    "$here/merge.sbatch" "$out")
merge=${merge%%;*}
echo "submitted $cmd shards $shards (array 0-$((n - 1))) and their merge $merge into $out/merged"
$wait || exit 0
# Until neither the array nor the merge is in the queue (finished jobs stay visible to scontrol
# for MinJobAge, 300 s by default).
while [ -n "$(squeue -h -j "$shards,$merge" -o %i 2>/dev/null)" ]; do
    sleep 1
done
state() { scontrol show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -n 1; }
failed=0
for ((i = 0; i < n; i++)); do
    s=$(state "${shards}_$i")
    if [ "$s" != COMPLETED ]; then
        failed=1
        echo "shard $i of $n: ${s:-unknown state}; the end of $out/logs/shard-$i.out:" >&2
        tail -n 3 "$out/logs/shard-$i.out" >&2 || true
    fi
done
m=$(state "$merge")
if [ "$failed" -ne 0 ] || [ "$m" != COMPLETED ]; then
    echo "merge $merge: ${m:-unknown state}; nothing merged into $out/merged" >&2
    [ "$m" = COMPLETED ] || [ ! -s "$out/logs/merge.out" ] || tail -n 3 "$out/logs/merge.out" >&2
    exit 1
fi
echo "merged into $out/merged"
