# A safecell sweep as a Kubernetes Indexed Job: pod i runs shard i/N and
# writes to the shared volume; then the merge Job combines the shards.
#
#   docker build -f deploy/Dockerfile -t safecell:0.1.0 .   # and push it where the cluster pulls from
#   kubectl apply -f deploy/kubernetes/sweep-job.yaml
#   kubectl wait --for=condition=complete --timeout=2h job/safecell-sweep-test3
#   kubectl apply -f deploy/kubernetes/merge-job.yaml
#
# N appears twice below (spec.completions and the --shard argument): keep
# them equal. Kubernetes sets JOB_COMPLETION_INDEX (0 .. N-1) in each pod.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: safecell-results
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: safecell-sweep-test3
  labels:
    app.kubernetes.io/name: safecell
    app.kubernetes.io/component: sweep
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimit: 4
  template:
    metadata:
      labels:
        app.kubernetes.io/name: safecell
        app.kubernetes.io/component: sweep
    spec:
      restartPolicy: Never
      containers:
        - name: sweep
          image: safecell:0.1.0
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec safecell sweep scenarios/test3.toml
              --runs 1000 --seed 1 --jobs 4
              --shard "${JOB_COMPLETION_INDEX}/16"
              --out "/results/test3/shard-${JOB_COMPLETION_INDEX}"
              --resume --quiet
          resources:
            requests:
              cpu: "4"
              memory: 1Gi
            limits:
              cpu: "4"
              memory: 2Gi
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: safecell-results
