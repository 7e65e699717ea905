# One shard of a planned study per pod: an Indexed Job whose pods get
# JOB_COMPLETION_INDEX = 0..completions-1; terrasim runs shard
# JOB_COMPLETION_INDEX of --shards (keep it equal to `completions`).
# The study folder (manifest.json, runs/) lives on a shared volume; the
# image holds terrasim and the repository (scenarios, URDFs, terrain) at
# the paths the manifest names (plan inside the same image, e.g. with
# `kubectl run ... terrasim plan STUDY --out /study`).
# A failed pod is retried (backoffLimitPerIndex); a retried pod skips
# every run whose result it finds.
apiVersion: batch/v1
kind: Job
metadata:
  name: terrasim-study
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 4
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: terrasim:latest
          command: ["terrasim", "run", "/study/manifest.json", "--shards", "8", "--threads", "1"]
          resources:
            requests:
              cpu: "1"
              memory: 512Mi
          volumeMounts:
            - name: study
              mountPath: /study
      volumes:
        - name: study
          persistentVolumeClaim:
            claimName: terrasim-study
