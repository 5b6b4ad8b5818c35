# An Indexed Job: pod I of N renders its share of the samples (--part I/N), as the Slurm array
# task does (slurm-render.sh); k8s-merge-job.yaml joins the parts. Kubernetes sets
# JOB_COMPLETION_INDEX in each pod; PART_COUNT must equal `completions`.
#
#   docker build -t strata:latest .          # or: cargo xtask docker
#   kubectl apply -f docs/batch/k8s-render-job.yaml
#   kubectl wait --for=condition=complete --timeout=-1s job/strata-render
#   kubectl apply -f docs/batch/k8s-merge-job.yaml
#
# The parts go to a volume every pod mounts (a ReadWriteMany claim, `strata-shared`). Without a
# GPU the image renders on lavapipe (Mesa's software Vulkan, on the pod's CPUs). On a GPU node,
# uncomment the two GPU lines: the NVIDIA container runtime then mounts its Vulkan ICD, which the
# Vulkan loader in the image prefers to lavapipe.
apiVersion: batch/v1
kind: Job
metadata:
  name: strata-render
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: render
          image: strata:latest
          command:
            - sh
            - -c
            - >-
              mkdir -p "$PARTS" &&
              strata render "$SCENE" --spp "$SPP" --part "$JOB_COMPLETION_INDEX/$PART_COUNT"
              --quiet $STRATA_FLAGS -o "$PARTS/part-$JOB_COMPLETION_INDEX.exr"
          env:
            - name: SCENE
              value: /opt/strata/scenes/cornell-box.gltf
            - name: SPP
              value: "4096"
            - name: PART_COUNT
              value: "16"
            - name: PARTS
              value: /shared/parts
            - name: STRATA_FLAGS
              value: --width 512 --height 512
            # - name: NVIDIA_DRIVER_CAPABILITIES   # GPU nodes: the runtime's Vulkan ICD
            #   value: compute,graphics,utility
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
            # limits: {nvidia.com/gpu: 1}          # GPU nodes
          volumeMounts:
            - name: shared
              mountPath: /shared
      volumes:
        - name: shared
          persistentVolumeClaim:
            claimName: strata-shared
