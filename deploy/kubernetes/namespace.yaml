# The namespace of the arlequin design service. Its pods meet the "restricted" Pod Security
# Standard (non-root, no privilege escalation, every capability dropped, RuntimeDefault seccomp),
# so the namespace enforces it.
apiVersion: v1
kind: Namespace
metadata:
  name: arlequin
  labels:
    app.kubernetes.io/part-of: arlequin
    pod-security.kubernetes.io/enforce: restricted
    pod-security.kubernetes.io/enforce-version: latest
