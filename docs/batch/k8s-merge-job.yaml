# The step after k8s-render-job.yaml: one image from every part. `strata merge` refuses parts of
# other scenes or settings, overlapping ranges and missing ones, and damaged files (their CRC).
apiVersion: batch/v1
kind: Job
metadata:
  name: strata-merge
spec:
  completions: 1
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: strata:latest
          command:
            - sh
            - -c
            - mkdir -p "$(dirname "$OUT")" && strata merge "$PARTS"/part-*.strata -o "$OUT"
          env:
            - name: PARTS
              value: /shared/parts
            - name: OUT
              value: /shared/out/merged.exr
          volumeMounts:
            - name: shared
              mountPath: /shared
      volumes:
        - name: shared
          persistentVolumeClaim:
            claimName: strata-shared
