# The token shared by the coordinator, the workers and the clients (authorization: Bearer ...).
# An example only: do not commit a real token. Create the real Secret from a file instead:
#
#   umask 077; od -An -tx1 -N32 /dev/urandom | tr -d ' \n' > arlequin-token
#   kubectl -n arlequin create secret generic arlequin-token --from-file=token=arlequin-token
#
# Both pods mount it at /run/secrets/arlequin/token and read it with --token-file.
apiVersion: v1
kind: Secret
metadata:
  name: arlequin-token
  namespace: arlequin
  labels:
    app.kubernetes.io/part-of: arlequin
type: Opaque
stringData:
  token: change-me-to-a-long-random-string
