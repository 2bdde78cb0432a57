# An example autoscaler of the workers (needs the metrics-server). A worker uses all of its CPU
# while jobs have runs to hand out and almost none when they do not, so CPU utilization tells
# whether more workers would help. Scaling down is harmless (the runs of a removed worker are
# re-queued) but wastes the runs in flight: the 5-minute window damps it.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: arlequin-worker
  namespace: arlequin
  labels:
    app.kubernetes.io/name: arlequin-worker
    app.kubernetes.io/part-of: arlequin
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: arlequin-worker
  minReplicas: 1
  maxReplicas: 16
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70 # of the requests (1 CPU per worker)
  behavior:
    scaleUp:
      stabilizationWindowSeconds: 0
      policies:
        - type: Pods
          value: 4
          periodSeconds: 60
    scaleDown:
      stabilizationWindowSeconds: 300
      policies:
        - type: Pods
          value: 2
          periodSeconds: 60
