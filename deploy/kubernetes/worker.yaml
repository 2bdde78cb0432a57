# The workers: stateless `arlequin-worker` pods that dial the coordinator's Service and simulate
# the runs it hands out. Scale them at will (kubectl -n arlequin scale deployment/arlequin-worker
# --replicas=N, or the HorizontalPodAutoscaler in hpa.yaml): the runs in flight on a removed pod
# go back to the queue, and the designs stay bit-identical to the embedded engine's.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: arlequin-worker
  namespace: arlequin
  labels:
    app.kubernetes.io/name: arlequin-worker
    app.kubernetes.io/part-of: arlequin
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: arlequin-worker
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxSurge: 25%
      maxUnavailable: 25%
  template:
    metadata:
      labels:
        app.kubernetes.io/name: arlequin-worker
        app.kubernetes.io/part-of: arlequin
    spec:
      # SIGTERM: the worker closes its stream (its unfinished runs are re-queued at once) and
      # exits 0 within a second.
      terminationGracePeriodSeconds: 10
      enableServiceLinks: false
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001 # makes the Secret's file group-readable by the worker
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: worker
          # Build it with deploy/build-images.sh (or deploy/Dockerfile), push it to a registry
          # the cluster pulls from, and put that name here.
          image: arlequin-worker:local
          imagePullPolicy: IfNotPresent
          # No --slots: a worker runs one simulation per core it may use, here its CPU limit
          # (rounded down, at least 1). --health-listen serves the gRPC health service, SERVING
          # only while the worker holds a session with the coordinator.
          args:
            - --coordinator
            - http://arlequin-coordinator:50051
            - --token-file
            - /run/secrets/arlequin/token
            - --health-listen
            - 0.0.0.0:50052
          env:
            - name: ARLEQUIN_LOG
              value: info
          ports:
            - name: health
              containerPort: 50052
              protocol: TCP
          # Readiness only (shown by `kubectl get pods`): a worker is ready while connected. No
          # liveness probe: a worker that lost the coordinator keeps redialling it by itself
          # (backoff of at most 5 s), and restarting it would not bring the coordinator back.
          readinessProbe:
            grpc:
              port: 50052
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          resources:
            # One simulation per slot; a worker process uses a few MiB.
            requests:
              cpu: "1"
              memory: 64Mi
            limits:
              cpu: "2"
              memory: 256Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: token
              mountPath: /run/secrets/arlequin
              readOnly: true
      volumes:
        - name: token
          secret:
            secretName: arlequin-token
            defaultMode: 0440
