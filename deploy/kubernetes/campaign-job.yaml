# A quadviz campaign as a Kubernetes Indexed Job: one pod per shard, each writing its results to
# a shared volume. Kubernetes sets JOB_COMPLETION_INDEX (0..completions−1) in each pod but not the
# count, so the count goes on the command line (--shards, equal to `completions`).
#
#   kubectl apply -f deploy/kubernetes/campaign-job.yaml
#   kubectl wait --for=condition=complete job/quadviz-campaign --timeout=24h
#   kubectl apply -f deploy/kubernetes/campaign-job.yaml -l step=merge   # or the Job below by name
#
# The image holds the quadviz binary; the volume `quadviz-data` holds the campaign, its base
# scenario, and the results (a ReadWriteMany claim, e.g. NFS). quadviz's tests run the same
# shards locally with JOB_COMPLETION_INDEX set.
apiVersion: batch/v1
kind: Job
metadata:
  name: quadviz-campaign
  labels: { app: quadviz, step: shards }
spec:
  completionMode: Indexed
  completions: 8        # shards
  parallelism: 8
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: quadviz:latest
          command: ["/bin/sh", "-c"]
          args:
            - >-
              quadviz campaign /data/campaigns/paper-robustness.toml --quiet --shards 8
              --out /data/results/shard-$JOB_COMPLETION_INDEX.parquet
          resources:
            requests: { cpu: "2", memory: 512Mi }
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim: { claimName: quadviz-data }
---
# Once the shards are complete: merge them into one results file and summary.
apiVersion: batch/v1
kind: Job
metadata:
  name: quadviz-campaign-merge
  labels: { app: quadviz, step: merge }
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: quadviz:latest
          command:
            - quadviz
            - campaign
            - merge
            - /data/results
            - --out
            - /data/paper-robustness.parquet
            - --summary
            - /data/paper-robustness.json
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim: { claimName: quadviz-data }
