#!/bin/bash
# Shards, then their merge: Kubernetes Jobs have no dependencies, so wait in between.
set -euo pipefail
here=$(dirname "$0")
kubectl apply -f "$here/shards-job.yaml"
kubectl wait --for=condition=complete --timeout=2h job/tirelab-chapter5-shards
kubectl apply -f "$here/merge-job.yaml"
kubectl wait --for=condition=complete --timeout=15m job/tirelab-chapter5-merge
