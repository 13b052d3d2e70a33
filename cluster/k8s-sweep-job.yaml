# One shard of an `impedance-lab sweep` per pod of a Kubernetes Indexed Job: pod I runs
# `--shard I/N` with I = $JOB_COMPLETION_INDEX and N = completions (keep the two 16s equal), and
# writes /results/shard-I.csv to a shared volume.
#
#   kubectl apply -f cluster/k8s-sweep-job.yaml
#   kubectl wait --for=condition=complete job/impedance-sweep --timeout=2h
#   # then, in any pod that mounts the volume:
#   impedance-lab sweep merge /results/shard-*.csv --out /results/sweep.csv
#
# The image needs the impedance-lab binary on PATH (cluster/Dockerfile copies a release build).
apiVersion: batch/v1
kind: Job
metadata:
  name: impedance-sweep
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimit: 4
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: impedance-lab:latest
          command: ["sh", "-c"]
          args:
            - >-
              impedance-lab sweep -s paper-3 --runs 100000 --set sim.dt=1e-3
              --sample plant.m1=uniform:1.12:1.68 --sample plant.m2=uniform:0.64:0.96
              --sample plant.l1=uniform:0.304:0.456 --sample plant.l2=uniform:0.232:0.348
              --shard "$JOB_COMPLETION_INDEX/16" --threads 2
              --out "/results/shard-$JOB_COMPLETION_INDEX.csv.part"
              && mv "/results/shard-$JOB_COMPLETION_INDEX.csv.part" "/results/shard-$JOB_COMPLETION_INDEX.csv"
          resources:
            requests:
              cpu: "2"
              memory: 64Mi
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: impedance-results
