# A quadviz campaign as a Kubernetes Indexed Job: one pod per shard, each writing its results to
# a shared volume. Kubernetes sets JOB_COMPLETION_INDEX (0..completions−1) in each pod but not the
# count, so the count goes on the command line (--shards, equal to `completions`).
#
#   kubectl apply -f deploy/kubernetes/campaign-shards.yaml
#   kubectl wait --for=condition=complete job/quadviz-campaign --timeout=24h
#   kubectl apply -f deploy/kubernetes/campaign-merge.yaml
#
# This file holds the shards only: the merge is a file of its own so that applying this one
# starts no merge. Apply it only once the wait has returned 0 (every shard succeeded). If the Job
# fails, the wait does not notice: it waits out its timeout and exits non-zero
# (`kubectl get job quadviz-campaign` shows the failure sooner).
#
# The image holds the quadviz binary (deploy/kubernetes/Containerfile builds it); the volume
# `quadviz-data` holds the campaign, its base scenario, and the results (a ReadWriteMany claim,
# e.g. NFS). quadviz's tests run the same shards locally with JOB_COMPLETION_INDEX set, and
# validate this file against the Kubernetes schema (tests/it/deploy.rs).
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
