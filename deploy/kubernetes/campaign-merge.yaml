# The merge of a quadviz campaign's shards (campaign-shards.yaml) into one results file and
# summary: apply it only once every shard has succeeded.
#
#   kubectl apply -f deploy/kubernetes/campaign-shards.yaml
#   kubectl wait --for=condition=complete job/quadviz-campaign --timeout=24h
#   kubectl apply -f deploy/kubernetes/campaign-merge.yaml
#
# `quadviz campaign merge` refuses an incomplete shard set (exit 1), and a bad input exits 2:
# neither gets better on a retry, so either fails the Job at once. backoffLimit allows one retry
# for anything else (a pod evicted or killed by a signal, say).
apiVersion: batch/v1
kind: Job
metadata:
  name: quadviz-campaign-merge
  labels: { app: quadviz, step: merge }
spec:
  backoffLimit: 1
  podFailurePolicy:
    rules:
      - action: FailJob
        onExitCodes: { containerName: merge, operator: In, values: [1, 2] }
  template:
    spec:
      restartPolicy: Never     # podFailurePolicy requires it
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
