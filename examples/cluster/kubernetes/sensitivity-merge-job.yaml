# The merge of tirelab-sensitivity-shards (apply once that Job is complete: `run.sh sensitivity`
# waits for it): sensitivity.json and sensitivity.svg, byte-identical to an unsharded run's.
apiVersion: batch/v1
kind: Job
metadata:
  name: tirelab-sensitivity-merge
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
            - exec tirelab merge /results/sensitivity/shard-* --out /results/sensitivity/merged
          volumeMounts:
            - {name: results, mountPath: /results}
      volumes:
        - name: results
          persistentVolumeClaim: {claimName: tirelab-results}
