#!/bin/bash
# Merge the shards of a tirelab study (submit.sh starts it after every shard succeeded).
#SBATCH --job-name=tirelab-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=00:15:00
set -euo pipefail
out=${1:?output folder}
# The merge refuses a missing, duplicated or foreign shard, naming it.
exec tirelab merge "$out"/shard-* --out "$out/merged"
