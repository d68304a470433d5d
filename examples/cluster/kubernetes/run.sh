#!/bin/bash
# Shards, then their merge: Kubernetes Jobs have no dependencies, so wait in between.
#   run.sh              the study of chapter 5 (shards-job.yaml, then merge-job.yaml)
#   run.sh sensitivity  a Sobol analysis (sensitivity-shards-job.yaml, then sensitivity-merge-job.yaml)
set -euo pipefail
here=$(dirname "$0")
case ${1:-study} in
study) job=tirelab-chapter5 shards=shards-job.yaml merge=merge-job.yaml ;;
sensitivity) job=tirelab-sensitivity shards=sensitivity-shards-job.yaml merge=sensitivity-merge-job.yaml ;;
*) echo "usage: run.sh [study|sensitivity]" >&2 && exit 2 ;;
esac
kubectl apply -f "$here/$shards"
kubectl wait --for=condition=complete --timeout=2h "job/$job-shards"
kubectl apply -f "$here/$merge"
kubectl wait --for=condition=complete --timeout=15m "job/$job-merge"
