apiVersion: v1
kind: Service
metadata:
  name: strapgrav-api
  namespace: strapgrav
spec:
  selector: {app: strapgrav, component: api}
  ports:
    - {name: http, port: 80, targetPort: http}
