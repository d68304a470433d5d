# A tirelab study as a Kubernetes Indexed Job: 7 pods, JOB_COMPLETION_INDEX 0..6, each running one
# shard into a shared volume. Apply, wait for completion, then apply merge-job.yaml (run.sh does all
# three). `completions` must equal --shard-count.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: tirelab-results
spec:
  accessModes: ["ReadWriteMany"]   # every shard pod writes its own folder on it
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: tirelab-chapter5-shards
spec:
  completionMode: Indexed
  completions: 7
  parallelism: 7
  backoffLimit: 6            # a retried pod reruns its index; tirelab skips what its journal holds
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          # Any image with tirelab on PATH and the repository's studies/ in its working directory
          # (e.g. built from this repository with `cargo install --path .`).
          image: registry.example.com/tirelab:0.1.0
          workingDir: /opt/tirelab
          command: ["sh", "-c"]
          args:
            - >-
              exec tirelab study studies/chapter5.toml --shard-count 7
              --out /results/chapter5/shard-$JOB_COMPLETION_INDEX --threads 2 --quiet
          resources:
            requests: {cpu: "2", memory: 512Mi}
            limits: {cpu: "2", memory: 1Gi}
          volumeMounts:
            - {name: results, mountPath: /results}
      volumes:
        - name: results
          persistentVolumeClaim: {claimName: tirelab-results}
