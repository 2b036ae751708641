# radish-extractor: stateless, so a Deployment scaled by CPU (extractor-hpa.yaml).
# It binds 0.0.0.0 on purpose: inside a pod, loopback is unreachable from the
# Service; the binary's own default stays 127.0.0.1.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: radish-extractor
  labels:
    app.kubernetes.io/name: radish-extractor
    app.kubernetes.io/part-of: radish
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: radish-extractor
  template:
    metadata:
      labels:
        app.kubernetes.io/name: radish-extractor
        app.kubernetes.io/part-of: radish
    spec:
      # Longer than the 5 s drain after SIGTERM (services/common/server_main.h).
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
      containers:
        - name: radish-extractor
          image: radish:0.1.0
          command:
            - radish-extractor
            - --listen
            - 0.0.0.0:50051
            # One worker per CPU of the limit: the default (one per core)
            # would count the node's cores, not the pod's.
            - --workers
            - "2"
            # Prometheus /metrics (plain HTTP): keep it inside the cluster.
            - --metrics_listen
            - 0.0.0.0:9151
          ports:
            - name: grpc
              containerPort: 50051
            - name: metrics
              containerPort: 9151
          env:
            # Mesa's shader cache (llvmpipe) on the writable scratch volume.
            - name: XDG_CACHE_HOME
              value: /tmp/cache
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              cpu: "2"
              # Up to 4 x workers queued meshes of up to --max_mesh_bytes.
              memory: 4Gi
          # "": NOT_SERVING while every call slot is taken or the render
          # queue is full, so the pod leaves the Service until it has room.
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 5
            failureThreshold: 2
          # "liveness" stays SERVING under load: a busy pod is not restarted.
          livenessProbe:
            grpc:
              port: 50051
              service: liveness
            initialDelaySeconds: 10
            periodSeconds: 10
            failureThreshold: 3
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: tmp
          emptyDir: {}
