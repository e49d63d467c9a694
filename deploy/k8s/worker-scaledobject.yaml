# Scales the workers with the queue (KEDA, PostgreSQL scaler): one worker
# pod per queued or running job, between 1 and 20 pods.
apiVersion: keda.sh/v1alpha1
kind: TriggerAuthentication
metadata:
  name: strapgrav-db
  namespace: strapgrav
spec:
  secretTargetRef:
    - parameter: connection
      name: strapgrav-db
      key: STRAPGRAV_DB
---
apiVersion: keda.sh/v1alpha1
kind: ScaledObject
metadata:
  name: strapgrav-worker
  namespace: strapgrav
spec:
  scaleTargetRef:
    name: strapgrav-worker
  minReplicaCount: 1
  maxReplicaCount: 20
  pollingInterval: 15
  cooldownPeriod: 300
  triggers:
    - type: postgresql
      authenticationRef:
        name: strapgrav-db
      metadata:
        query: "SELECT count(*) FROM jobs WHERE state IN ('queued', 'running') AND run_after <= now() + interval '1 minute'"
        targetQueryValue: "1"
