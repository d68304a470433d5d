# The merge of tirelab-chapter5-shards (apply once that Job is complete: run.sh waits for it).
apiVersion: batch/v1
kind: Job
metadata:
  name: tirelab-chapter5-merge
spec:
  completions: 1
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: registry.example.com/tirelab:0.1.0
          workingDir: /opt/tirelab
          command: ["sh", "-c"]
          args:
            - exec tirelab merge /results/chapter5/shard-* --out /results/chapter5/merged
          volumeMounts:
            - {name: results, mountPath: /results}
      volumes:
        - name: results
          persistentVolumeClaim: {claimName: tirelab-results}
