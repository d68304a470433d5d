# The Sobol analysis of an optimisation study as a Kubernetes Indexed Job: 8 pods, each evaluating
# its shard of the design's sample blocks (N = 1024 rows: 256 blocks of 4), then merged by
# sensitivity-merge-job.yaml (`run.sh sensitivity` applies both, waiting in between). Every pod
# gets the same flags: the merge checks that the shards are of one analysis (study, --samples,
# --seed, --method... and the tirelab version). `completions` must equal --shard-count.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: tirelab-results
spec:
  accessModes: ["ReadWriteMany"]   # the same claim as shards-job.yaml's (apply is idempotent)
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: tirelab-sensitivity-shards
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 6            # a retried pod reruns its index; tirelab skips the blocks it journaled
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: registry.example.com/tirelab:0.1.0
          workingDir: /opt/tirelab
          command: ["sh", "-c"]
          args:
            - >-
              exec tirelab sensitivity studies/optimise-cubic-split.toml --samples 1024 --seed 1
              --shard-count 8 --out /results/sensitivity/shard-$JOB_COMPLETION_INDEX
              --threads 2 --quiet
          resources:
            requests: {cpu: "2", memory: 512Mi}
            limits: {cpu: "2", memory: 1Gi}
          volumeMounts:
            - {name: results, mountPath: /results}
      volumes:
        - name: results
          persistentVolumeClaim: {claimName: tirelab-results}
