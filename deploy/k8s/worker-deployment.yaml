# Workers: claim jobs from the PostgreSQL queue. More pods = more jobs in
# parallel; a killed pod loses at most one lease (60 s) of its job.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: strapgrav-worker
  namespace: strapgrav
  labels: {app: strapgrav, component: worker}
spec:
  replicas: 1
  selector:
    matchLabels: {app: strapgrav, component: worker}
  template:
    metadata:
      labels: {app: strapgrav, component: worker}
    spec:
      # SIGTERM: running jobs get --grace-s 30 s to finish, then are handed back.
      terminationGracePeriodSeconds: 60
      containers:
        - name: worker
          image: strapgrav:0.1.0
          args: ["worker", "--workers", "1", "--grace-s", "30"]
          envFrom:
            - secretRef: {name: strapgrav-db}
          env:
            - {name: TMPDIR, value: /scratch}
          volumeMounts:
            - {name: scratch, mountPath: /scratch}
          resources:
            requests: {cpu: "1", memory: 1Gi}
            limits: {memory: 4Gi}
          securityContext:
            runAsNonRoot: true
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
      volumes:
        - name: scratch
          emptyDir: {sizeLimit: 20Gi}
