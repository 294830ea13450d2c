apiVersion: apps/v1
kind: Deployment
metadata:
  name: skygvins-shard-0
  labels: {app.kubernetes.io/name: skygvins-server, skygvins/shard: "0"}
spec:
  replicas: 1                  # one replica per shard: robot state lives in the process (see README)
  strategy: {type: Recreate}   # never two replicas of one shard ingesting the same robots
  selector:
    matchLabels: {app.kubernetes.io/name: skygvins-server, skygvins/shard: "0"}
  template:
    metadata:
      labels: {app.kubernetes.io/name: skygvins-server, skygvins/shard: "0"}
    spec:
      terminationGracePeriodSeconds: 10   # the server stops within 2 s of SIGTERM
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: server
          image: localhost/skygvins:latest
          imagePullPolicy: IfNotPresent
          args: [skygvins-server, --config, /etc/skygvins/server.yaml]
          ports:
            - {name: http, containerPort: 8080}
          startupProbe:
            httpGet: {path: /livez, port: http}
            periodSeconds: 1
            failureThreshold: 30
          livenessProbe:
            httpGet: {path: /livez, port: http}
            periodSeconds: 10
            timeoutSeconds: 2
            failureThreshold: 3
          readinessProbe:
            httpGet: {path: /readyz, port: http}
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          resources:
            requests: {cpu: 500m, memory: 512Mi}
            limits: {cpu: "2", memory: 2Gi}   # ~4 robots at nominal rates per 2 cores (bench/)
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: config, mountPath: /etc/skygvins, readOnly: true}
            - {name: token, mountPath: /run/secrets/skygvins, readOnly: true}
            - {name: tmp, mountPath: /tmp}
            - {name: dshm, mountPath: /dev/shm}
      volumes:
        - name: config
          configMap: {name: skygvins-shard-0}
        - name: token
          secret: {secretName: skygvins-token, defaultMode: 0440}
        - name: tmp
          emptyDir: {sizeLimit: 64Mi}
        # Fast DDS shared memory: one 32 MiB segment per participant (proto/qos). A container's
        # default /dev/shm is 64 MiB; a memory-backed emptyDir mounted at /dev/shm in every
        # container of the pod (server and any replay/robot sidecar) is shared among them.
        - name: dshm
          emptyDir: {medium: Memory, sizeLimit: 256Mi}
