# kubectl apply -k deploy/k8s   (needs KEDA for worker-scaledobject.yaml)
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: strapgrav
resources:
  - namespace.yaml
  - database-secret.yaml
  - api-deployment.yaml
  - api-service.yaml
  - worker-deployment.yaml
  - worker-scaledobject.yaml
