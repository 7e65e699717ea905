# The merge, once the study Job has completed
# (kubectl wait --for=condition=complete job/terrasim-study): writes
# merged.csv and report.md into the shared study folder.
apiVersion: batch/v1
kind: Job
metadata:
  name: terrasim-merge
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: terrasim:latest
          command: ["terrasim", "merge", "/study"]
          volumeMounts:
            - name: study
              mountPath: /study
      volumes:
        - name: study
          persistentVolumeClaim:
            claimName: terrasim-study
