# One rngharness run as a Kubernetes Indexed Job of 64 shards, then a Job that merges them.
#
#   kubectl apply -f recipes/kubernetes-indexed-job.yaml          # the claim and the shards
#   kubectl wait --for=condition=complete --timeout=24h job/rngharness-shards
#   kubectl apply -f recipes/kubernetes-merge-job.yaml             # the merge
#   kubectl logs job/rngharness-merge                              # the summary
#
# Pod i gets JOB_COMPLETION_INDEX=i from Kubernetes and runs shard i of 64; every pod writes
# to one ReadWriteMany volume, where the merge finds the shards. The image must hold the
# rngharness binary. Change `completions` and the 64 in the command together.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: rngharness-results
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: rngharness-shards
spec:
  completionMode: Indexed
  completions: 64
  parallelism: 16
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: rngharness:latest
          resources:
            requests:
              cpu: "1"
          command: ["sh", "-c"]
          args:
            - >-
              exec rngharness run --profile deep xoshiro256++ --jobs 1
              --shard "$JOB_COMPLETION_INDEX/64"
              --json "/results/shard-$JOB_COMPLETION_INDEX.json" -q
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: rngharness-results
