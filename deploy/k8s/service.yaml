apiVersion: v1
kind: Service
metadata:
  name: skygvins-shard-0
  labels: {app.kubernetes.io/name: skygvins-server, skygvins/shard: "0"}
spec:
  type: ClusterIP              # reach it through an Ingress/gateway or `kubectl port-forward`
  selector: {app.kubernetes.io/name: skygvins-server, skygvins/shard: "0"}
  ports:
    - {name: http, port: 80, targetPort: http}
