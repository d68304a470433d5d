#!/usr/bin/env bash
# The cluster path on a real scheduler: a single-host Slurm cluster (Debian's slurm-wlm and munge,
# no systemd), the shipped example (examples/cluster/slurm/submit.sh --wait) running a sharded
# optimisation study and a sharded sensitivity analysis, and their merged outputs compared file by
# file with unsharded runs (timing aside); then a shard that fails must fail the pipeline at once:
# submit.sh exits 1 with the shard's message and the merge job is cancelled, not left pending.
#   tests/cluster/slurm.sh [TIRELAB_BINARY]      (default target/release/tirelab; run as root)
# It installs the packages if they are missing, and stops exactly the daemons it started.
set -euo pipefail
repo="$(cd "$(dirname "$0")/../.." && pwd)"
bin="$(realpath "${1:-$repo/target/release/tirelab}")"
[ -x "$bin" ] || { echo "slurm.sh: no tirelab binary at $bin" >&2; exit 2; }
t0=$(date +%s)
# Run from inside a batch job, its variables would make the unsharded runs below shards.
unset SLURM_ARRAY_TASK_ID SLURM_ARRAY_TASK_MIN SLURM_ARRAY_TASK_MAX SLURM_ARRAY_TASK_STEP \
    SLURM_ARRAY_TASK_COUNT SLURM_ARRAY_JOB_ID SLURM_JOB_ID JOB_COMPLETION_INDEX

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
fi

work="$(mktemp -d)"
chmod 755 "$work"
pids=()
cleanup() {
    local status=$?
    for p in "${pids[@]}"; do
        kill "$p" 2>/dev/null || true
    done
    for p in "${pids[@]}"; do
        wait "$p" 2>/dev/null || true
    done
    if [ "$status" -ne 0 ] && [ -d "$work" ]; then
        for f in "$work"/slurmctld.log "$work"/slurmd.log; do
            [ -f "$f" ] && { echo "--- the end of $f" >&2; tail -n 20 "$f" >&2; }
        done
    fi
    rm -rf "$work"
}
trap cleanup EXIT

# munge: a fresh key and the daemon as the munge user, unless one already answers.
if ! (munge -n | unmunge) >/dev/null 2>&1; then
    mungekey --create --force 2>/dev/null || mungekey -c -f
    chown munge:munge /etc/munge/munge.key
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge
    setpriv --reuid=munge --regid=munge --init-groups munged --foreground >"$work/munged.log" 2>&1 &
    pids+=($!)
    for _ in $(seq 50); do
        (munge -n | unmunge) >/dev/null 2>&1 && break
        sleep 0.1
    done
    (munge -n | unmunge) >/dev/null 2>&1 || { echo "slurm.sh: munged did not start" >&2; exit 1; }
fi

# Slurm: one host, its own configuration and state in $work (SLURM_CONF points every command
# at it). Without cgroups (they do not work without systemd here); the node's memory declared,
# else a job asking --mem is refused; kill_invalid_depend, else a failed shard leaves the merge
# job pending forever.
host="$(hostname -s)"
mem_mb=$(($(sed -n 's/^MemTotal: *\([0-9]*\) kB/\1/p' /proc/meminfo) / 1024 * 9 / 10))
mkdir -p "$work/state" "$work/spool"
export SLURM_CONF="$work/slurm.conf"
cat >"$SLURM_CONF" <<CONF
ClusterName=tirelab-ci
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
DependencyParameters=kill_invalid_depend
MpiDefault=none
ReturnToService=2
MailProg=/bin/true
NodeName=$host CPUs=$(nproc) RealMemory=$mem_mb State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -D -f "$SLURM_CONF" >/dev/null 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >/dev/null 2>&1 &
pids+=($!)
for _ in $(seq 100); do
    [ "$(sinfo -h -o %T 2>/dev/null)" = idle ] && break
    sleep 0.2
done
[ "$(sinfo -h -o %T 2>/dev/null)" = idle ] || { echo "slurm.sh: the node is not idle: $(sinfo -h -o %T 2>&1)" >&2; exit 1; }
echo "slurm.sh: a one-host cluster up in $(($(date +%s) - t0)) s"

# The tasks find tirelab on PATH (sbatch exports the submitting environment).
mkdir -p "$work/bin"
ln -s "$bin" "$work/bin/tirelab"
export PATH="$work/bin:$PATH"
cd "$repo"
submit="$repo/examples/cluster/slurm/submit.sh"

# Timing, thread counts and a journal line's checksum (it covers its timing) are not results (as
# in .ci/outputs.sh).
untime() {
    sed -E -e '/"(wall_time_s|threads)": /d' \
        -e 's/"(time_s|wall_time_s|threads)": ?[0-9.e+-]+,?//g' -e 's/,"checksum":"[0-9a-f]+"//' \
        -e 's/[0-9.]+ ms wall//g; s/in [0-9.]+ s on [0-9]+ threads//g; s/in [0-9.]+ s//g' \
        -e 's/\| [0-9]+\.[0-9]+ \|$/| (time) |/' "$1"
}
# Every file of the unsharded folder $1 is in the merged folder $2 with the same content (timing
# aside), and the merge wrote nothing the unsharded run does not.
same() {
    local a="$1" b="$2" n=0
    diff <(cd "$a" && find . -type f | sort) <(cd "$b" && find . -type f | sort) ||
        { echo "slurm.sh: $b and $a hold different files" >&2; exit 1; }
    while IFS= read -r f; do
        cmp -s <(untime "$a/$f") <(untime "$b/$f") ||
            { echo "slurm.sh: $b/$f differs from the unsharded $a/$f" >&2; diff <(untime "$a/$f") <(untime "$b/$f") | head -n 10 >&2; exit 1; }
        n=$((n + 1))
    done < <(cd "$a" && find . -type f | sort)
    echo "slurm.sh: $n files of $b equal the unsharded run's"
}

# A sharded optimisation study (3 runs over 3 shards) and a sharded Sobol analysis.
t=$(date +%s)
"$submit" --wait studies/same-static-point.toml 3 "$work/opt"
tirelab study studies/same-static-point.toml --out "$work/opt-whole" --quiet >/dev/null
same "$work/opt-whole" "$work/opt/merged"
echo "slurm.sh: sharded study in $(($(date +%s) - t)) s"
t=$(date +%s)
"$submit" --wait studies/optimise-cubic-split.toml 4 "$work/sa" sensitivity --samples 16
tirelab sensitivity studies/optimise-cubic-split.toml --samples 16 --out "$work/sa-whole" --quiet >/dev/null
same "$work/sa-whole" "$work/sa/merged"
echo "slurm.sh: sharded sensitivity analysis in $(($(date +%s) - t)) s"

# A failing shard: task 1 runs tirelab with a bad --tolerance. submit.sh --wait must exit 1 within a
# minute, with the shard's own message, and the merge job must have been cancelled.
mkdir -p "$work/failbin"
cat >"$work/failbin/tirelab" <<SH
#!/bin/sh
if [ "\$SLURM_ARRAY_TASK_ID" = 1 ]; then exec "$bin" "\$@" --tolerance -1; fi
exec "$bin" "\$@"
SH
chmod +x "$work/failbin/tirelab"
t=$(date +%s)
status=0
PATH="$work/failbin:$PATH" timeout 60 "$submit" --wait studies/same-static-point.toml 3 "$work/fail" \
    >"$work/fail.out" 2>"$work/fail.err" || status=$?
cat "$work/fail.err"
[ "$status" -eq 1 ] || { echo "slurm.sh: a failed shard gave submit.sh exit $status, not 1" >&2; exit 1; }
grep -q -- "--tolerance = -1" "$work/fail.err" || { echo "slurm.sh: the shard's message is not shown" >&2; exit 1; }
grep -q "CANCELLED" "$work/fail.err" || { echo "slurm.sh: the merge job was not cancelled" >&2; exit 1; }
[ ! -e "$work/fail/merged" ] || { echo "slurm.sh: a merge ran despite the failed shard" >&2; exit 1; }
[ -z "$(squeue -h -o %i)" ] || { echo "slurm.sh: jobs left in the queue: $(squeue -h)" >&2; exit 1; }
echo "slurm.sh: a failed shard failed the pipeline in $(($(date +%s) - t)) s"
echo "ok: Slurm: sharded study and sensitivity analysis equal their unsharded runs; a failed shard fails visibly ($(($(date +%s) - t0)) s)"
