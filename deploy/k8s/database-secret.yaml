# The external PostgreSQL every pod uses (the embedded database is for
# single machines). Replace the URL, or create the secret yourself:
#   kubectl -n strapgrav create secret generic strapgrav-db \
#     --from-literal=STRAPGRAV_DB='postgresql://strapgrav:SECRET@postgres.example:5432/strapgrav'
apiVersion: v1
kind: Secret
metadata:
  name: strapgrav-db
  namespace: strapgrav
type: Opaque
stringData:
  STRAPGRAV_DB: "postgresql://strapgrav:CHANGE-ME@postgres.strapgrav.svc:5432/strapgrav?sslmode=prefer"
