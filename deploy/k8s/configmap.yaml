# Server configuration of one shard (see ../README.md, "Scaling by robot-id shards").
apiVersion: v1
kind: ConfigMap
metadata:
  name: skygvins-shard-0
data:
  server.yaml: |
    http:
      host: 0.0.0.0          # the pod's address; the Service is the only way in
      port: 8080
      threads: 12
      max_sse_clients: 8
      web_root: /opt/skygvins/share/skygvins/web
    auth:
      token_file: /run/secrets/skygvins/token
    dds:
      domain_id: 42
      transport: shm+udp     # robots in the same pod (sidecars) share /dev/shm and loopback
      interfaces: [127.0.0.1]
    robots:
      max_robots: 16
      allowed: []            # shard's robot ids; empty = any (single shard)
      stale_after_s: 2.0
    estimator:
      mode: skygvins
      rig_file: ""           # the robots' sensor rig (dataset.yaml format); "" = estimator defaults
    log_level: info
