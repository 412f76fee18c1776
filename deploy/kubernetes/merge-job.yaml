# Combine the shards of sweep-job.yaml once that Job is complete:
#   kubectl wait --for=condition=complete --timeout=2h job/safecell-sweep-test3
#   kubectl apply -f deploy/kubernetes/merge-job.yaml
# The merged results land in /results/test3/all on the shared volume.
apiVersion: batch/v1
kind: Job
metadata:
  name: safecell-merge-test3
  labels:
    app.kubernetes.io/name: safecell
    app.kubernetes.io/component: merge
spec:
  backoffLimit: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: safecell
        app.kubernetes.io/component: merge
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: safecell:0.1.0
          command: ["/bin/sh", "-c"]
          # merge refuses unless every shard 0..N-1 is there exactly once.
          args:
            - exec safecell merge /results/test3/shard-* --out /results/test3/all
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: safecell-results
