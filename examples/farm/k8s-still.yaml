# A tiled still as a Kubernetes Indexed Job: pod I renders tile I of 16 and writes its
# part to a shared volume; $JOB_COMPLETION_INDEX is the index, as --tile auto/16 reads it.
#   kubectl apply -f examples/farm/k8s-still.yaml
#   kubectl wait --for=condition=complete job/glint-still --timeout=1h
#   glint merge /shared/parts/tile_*.exr -o still.png     (on any machine with the volume)
# The image must contain the glint binary and the scene; the volume claim must be
# ReadWriteMany (NFS, CephFS, ...) so that every pod and the merge see the same parts.
apiVersion: batch/v1
kind: Job
metadata:
  name: glint-still
spec:
  completionMode: Indexed
  completions: 16          # N: keep it equal to the N of --tile auto/N below
  parallelism: 16
  backoffLimitPerIndex: 2  # a failed pod is retried with its own index (Kubernetes 1.29+)
  maxFailedIndexes: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: glint
          image: glint:0.1.0   # an image you build with the glint binary and the scenes
          command:
            - glint
            - render
            - /scenes/cornell_path.toml
            - --tile
            - auto/16
            - -o
            - /shared/parts/tile_####.exr
          resources:
            requests:
              cpu: "16"
            limits:
              cpu: "16"
          volumeMounts:
            - name: shared
              mountPath: /shared
      volumes:
        - name: shared
          persistentVolumeClaim:
            claimName: glint-shared
