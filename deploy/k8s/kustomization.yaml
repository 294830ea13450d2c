# kubectl apply -k deploy/k8s     (after creating the token Secret, see secret.yaml)
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: skygvins
resources:
  - namespace.yaml
  - configmap.yaml
  - secret.yaml
  - deployment.yaml
  - service.yaml
commonLabels:                # (also understood by the kustomize inside older kubectl, e.g. Debian's 1.20)
  app.kubernetes.io/part-of: skygvins
