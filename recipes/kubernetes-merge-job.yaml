# The merge of recipes/kubernetes-indexed-job.yaml's 64 shards: apply it once that Job is
# complete. Its log holds the summary, /results/merged.json the report, and the Job fails
# when the merged run does (exit 1) or a shard is missing (exit 2).
apiVersion: batch/v1
kind: Job
metadata:
  name: rngharness-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: rngharness:latest
          command: ["sh", "-c"]
          args:
            - >-
              exec rngharness merge $(seq -f '/results/shard-%g.json' 0 63)
              --json /results/merged.json
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: rngharness-results
