# radish-index: one server owns its data directory (the store takes no lock
# and has no replication), so exactly one replica with its own volume.
# It binds 0.0.0.0 on purpose (see extractor-deployment.yaml).
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: radish-index
  labels:
    app.kubernetes.io/name: radish-index
    app.kubernetes.io/part-of: radish
spec:
  replicas: 1
  serviceName: radish-index
  selector:
    matchLabels:
      app.kubernetes.io/name: radish-index
  template:
    metadata:
      labels:
        app.kubernetes.io/name: radish-index
        app.kubernetes.io/part-of: radish
    spec:
      # Longer than the 5 s drain after SIGTERM (services/common/server_main.h)
      # plus committing the inserts still queued.
      terminationGracePeriodSeconds: 60
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        # Makes the volume writable by the non-root user.
        fsGroup: 10001
      containers:
        - name: radish-index
          image: radish:0.1.0
          command:
            - radish-index
            - --listen
            - 0.0.0.0:50052
            - --data
            - /data
            # One search worker per CPU of the limit, not of the node.
            - --workers
            - "2"
            # Prometheus /metrics (plain HTTP): keep it inside the cluster.
            - --metrics_listen
            - 0.0.0.0:9152
          ports:
            - name: grpc
              containerPort: 50052
            - name: metrics
              containerPort: 9152
          resources:
            # About 2.5 KB a descriptor resident (docs/performance.md): 4 Gi
            # holds 1M descriptors with room for a pre-filter rebuild.
            requests:
              cpu: "2"
              memory: 4Gi
            limits:
              cpu: "2"
              memory: 8Gi
          # Opening replays the log before the server listens; give a large
          # index up to 10 minutes before liveness applies.
          startupProbe:
            grpc:
              port: 50052
              service: liveness
            periodSeconds: 5
            failureThreshold: 120
          # "": NOT_SERVING while every call slot is taken or the work queue
          # is full, so the pod leaves the Service until it has room.
          readinessProbe:
            grpc:
              port: 50052
            periodSeconds: 5
            failureThreshold: 2
          # "liveness" stays SERVING under load: a busy pod is not restarted.
          livenessProbe:
            grpc:
              port: 50052
              service: liveness
            periodSeconds: 10
            failureThreshold: 3
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: data
              mountPath: /data
  volumeClaimTemplates:
    - metadata:
        name: data
        labels:
          app.kubernetes.io/name: radish-index
          app.kubernetes.io/part-of: radish
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests:
            # The log (up to 256 MiB before compaction) plus two snapshots
            # during compaction, at about 2.3 KB a descriptor each.
            storage: 20Gi
