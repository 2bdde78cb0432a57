# kubectl apply -k deploy/kubernetes    (after creating the Secret arlequin-token: see README.md)
#
# The image names, for a registry of your own:
#   cd deploy/kubernetes
#   kustomize edit set image arlequin-coordinator:local=REGISTRY/arlequin-coordinator:TAG
#   kustomize edit set image arlequin-worker:local=REGISTRY/arlequin-worker:TAG
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - namespace.yaml
  - coordinator.yaml
  - worker.yaml
  - hpa.yaml
