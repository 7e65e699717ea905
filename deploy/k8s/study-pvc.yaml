# The shared study folder: ReadWriteMany, so every shard's pod writes its
# results into the same runs/ folder.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: terrasim-study
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 10Gi
