# HTTP API only (no workers in these pods); any replica serves any request.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: strapgrav-api
  namespace: strapgrav
  labels: {app: strapgrav, component: api}
spec:
  replicas: 2
  selector:
    matchLabels: {app: strapgrav, component: api}
  template:
    metadata:
      labels: {app: strapgrav, component: api}
    spec:
      # SIGTERM: stop accepting, drain requests in flight (≤ 30 s), exit.
      terminationGracePeriodSeconds: 60
      containers:
        - name: api
          image: strapgrav:0.1.0
          args: ["serve", "--listen", "0.0.0.0:8080", "--workers", "0"]
          envFrom:
            - secretRef: {name: strapgrav-db}
          env:
            - {name: STRAPGRAV_MAX_UPLOAD_MB, value: "4096"}
            - {name: STRAPGRAV_MAX_CONNECTIONS, value: "512"}
          ports:
            - {name: http, containerPort: 8080}
          readinessProbe:
            httpGet: {path: /healthz, port: http}
            periodSeconds: 5
          livenessProbe:
            httpGet: {path: /healthz, port: http}
            periodSeconds: 20
            failureThreshold: 6
          lifecycle:
            preStop:
              exec: {command: ["sleep", "5"]}  # let the Service stop routing first
          resources:
            requests: {cpu: 250m, memory: 256Mi}
            limits: {memory: 1Gi}
          securityContext:
            runAsNonRoot: true
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
