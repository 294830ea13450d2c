# The API bearer token. Do not commit a real one: create it instead with
#   kubectl -n skygvins create secret generic skygvins-token \
#     --from-literal=token="$(head -c 24 /dev/urandom | base64)"
# and drop this file from kustomization.yaml. The placeholder below is rejected by nobody, so
# replace it before exposing the Service.
apiVersion: v1
kind: Secret
metadata:
  name: skygvins-token
type: Opaque
stringData:
  token: REPLACE-ME-with-at-least-16-random-characters
