# A descent campaign as a Kubernetes Indexed Job: each pod flies one shard. Kubernetes
# exports JOB_COMPLETION_INDEX (0-based) but not the count, so the command gives it
# (`--shard auto/8` with completions: 8). The CSVs go to a shared volume; join them with
#   descent summarize --missing /campaign/shard-*.csv
apiVersion: batch/v1
kind: Job
metadata:
  name: descent-campaign
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 16        # a retried pod rewrites its shard's CSV from the start
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: descent
          image: descent:latest          # an image with the descent binary on PATH
          command: ["sh", "-c"]
          args:
            - >-
              descent mc bakry2022-dispersed --runs 100000 --seed 1
              --shard auto/8 --jobs 2 --quiet
              --csv /campaign/shard-${JOB_COMPLETION_INDEX}.csv
          resources:
            requests: { cpu: "2", memory: 256Mi }
          volumeMounts:
            - { name: campaign, mountPath: /campaign }
      volumes:
        - name: campaign
          persistentVolumeClaim: { claimName: descent-campaign }
