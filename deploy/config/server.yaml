# skygvins-server configuration for the containers (compose and Kubernetes mount it read-only at
# /etc/skygvins/server.yaml). Every key is validated; unknown keys are errors.
http:
  host: 0.0.0.0            # inside the container's own network namespace; publish it on 127.0.0.1 only
  port: 8080
  threads: 12
  max_sse_clients: 8       # each open dashboard holds one (must be < threads)
  web_root: /opt/skygvins/share/skygvins/web
auth:
  token_file: /run/secrets/skygvins_token
dds:
  domain_id: 42
  transport: shm+udp       # shared memory between containers of one pod / IPC namespace, loopback UDP for discovery
  interfaces: [127.0.0.1]
  qos_file: /etc/skygvins/skygvins_qos.xml
robots:
  max_robots: 16
  stale_after_s: 2.0
estimator:
  mode: skygvins
  rig_file: /data/street02/dataset.yaml   # sensor rig (extrinsics, cameras) of the simulated robots
log_level: info
