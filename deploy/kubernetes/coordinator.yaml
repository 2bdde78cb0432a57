# The coordinator: `arlequin serve` (the design loops, the job API and the sled store) as a
# StatefulSet of exactly one pod with its store on a PersistentVolumeClaim, and the Service that
# workers and clients dial (arlequin-coordinator.arlequin.svc:50051, gRPC over plain HTTP/2).
#
# One replica only: the store is a single-writer database (a second coordinator on the same
# volume would be refused its lock), and every job, candidate and result lives in it. A
# restarted or rescheduled pod reopens the volume and resumes the unfinished jobs.
apiVersion: v1
kind: Service
metadata:
  name: arlequin-coordinator
  namespace: arlequin
  labels:
    app.kubernetes.io/name: arlequin-coordinator
    app.kubernetes.io/part-of: arlequin
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: arlequin-coordinator
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: kubernetes.io/h2c
---
# The governing (headless) Service of the StatefulSet: gives the pod its stable DNS name
# arlequin-coordinator-0.arlequin-coordinator-headless.arlequin.svc.
apiVersion: v1
kind: Service
metadata:
  name: arlequin-coordinator-headless
  namespace: arlequin
  labels:
    app.kubernetes.io/name: arlequin-coordinator
    app.kubernetes.io/part-of: arlequin
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: arlequin-coordinator
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: arlequin-coordinator
  namespace: arlequin
  labels:
    app.kubernetes.io/name: arlequin-coordinator
    app.kubernetes.io/part-of: arlequin
spec:
  serviceName: arlequin-coordinator-headless
  replicas: 1 # never more: one store, one writer
  selector:
    matchLabels:
      app.kubernetes.io/name: arlequin-coordinator
  updateStrategy:
    type: RollingUpdate # the old pod stops (and flushes the store) before the new one starts
  persistentVolumeClaimRetentionPolicy:
    whenDeleted: Retain # deleting the StatefulSet keeps the store's claim
    whenScaled: Retain
  template:
    metadata:
      labels:
        app.kubernetes.io/name: arlequin-coordinator
        app.kubernetes.io/part-of: arlequin
    spec:
      # SIGTERM: health turns NOT_SERVING, each job's batch in progress ends, the store is
      # flushed, the worker streams close, exit 0; unfinished jobs resume at the next start.
      terminationGracePeriodSeconds: 30
      enableServiceLinks: false
      automountServiceAccountToken: false
      securityContext:
        # The images run as 10001:10001 (deploy/Dockerfile*, FROM scratch / distroless). A
        # freshly provisioned volume is usually owned by root: fsGroup makes the kubelet give it
        # (and the Secret's files) to group 10001, writable, so the non-root coordinator can
        # create /data/store in it.
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        fsGroupChangePolicy: OnRootMismatch
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: coordinator
          # Build it with deploy/build-images.sh (or deploy/Dockerfile), then tag and push it to
          # a registry the cluster pulls from, and put that name here (or use
          # `kustomize edit set image`).
          image: arlequin-coordinator:local
          imagePullPolicy: IfNotPresent
          args:
            - serve
            - --listen
            - 0.0.0.0:50051
            - --store
            - /data/store
            - --token-file
            - /run/secrets/arlequin/token
          env:
            - name: ARLEQUIN_LOG
              value: info
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
          # Native gRPC probes (Kubernetes 1.27+) on the standard health service, which needs no
          # token. The same check by hand: kubectl exec ... -- /arlequin health --addr 127.0.0.1:50051
          startupProbe: # a large store takes a while to open: up to 5 minutes
            grpc:
              port: 50051
            periodSeconds: 5
            failureThreshold: 60
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 5
            timeoutSeconds: 3
            failureThreshold: 2
          livenessProbe:
            grpc:
              port: 50051
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 6
          resources:
            # It races the candidates and records the results but simulates nothing; its store
            # caches at most 64 MiB (measured: some 15 MiB resident with small stores).
            requests:
              cpu: 500m
              memory: 256Mi
            limits:
              cpu: "2"
              memory: 1Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: store
              mountPath: /data
            - name: token
              mountPath: /run/secrets/arlequin
              readOnly: true
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: token
          secret:
            secretName: arlequin-token
            defaultMode: 0440 # root:10001 through fsGroup: readable by the coordinator only
        - name: tmp
          emptyDir:
            sizeLimit: 64Mi
  volumeClaimTemplates:
    - metadata:
        name: store
        labels:
          app.kubernetes.io/name: arlequin-coordinator
          app.kubernetes.io/part-of: arlequin
      spec:
        accessModes: ["ReadWriteOnce"]
        # storageClassName: fast-ssd   # default: the cluster's default StorageClass
        resources:
          requests:
            # Some 520 MB per million evaluations (docs in README.md, "The distributed service").
            storage: 10Gi
