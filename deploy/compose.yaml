# Sky-GVINS: the server and two replaying robots on simulated datasets.
#
#   podman build --format docker -f deploy/Dockerfile -t localhost/skygvins:latest .
#   mkdir -p deploy/secrets && head -c 24 /dev/urandom | base64 > deploy/secrets/token
#   docker-compose -f deploy/compose.yaml up          (or podman-compose / docker compose)
#   dashboard: http://127.0.0.1:8080/#token=<the token>
#
# Fast DDS and shared memory: the replays join the server's network namespace
# (network_mode: service:server) and IPC namespace (ipc: service:server), so DDS traffic stays on
# that namespace's loopback UDP and its /dev/shm and never touches a real network. Fast DDS's SHM
# transport maps one 32 MiB segment per participant (proto/qos/skygvins_qos.xml, segment_size)
# plus small port files in /dev/shm: three participants need ~100 MiB, more than the engine's
# 64 MiB default, hence shm_size 256m on the server (its /dev/shm is the one the robots share).
# All containers run as the same uid (10001) so the segments are readable by every participant.

x-image: &image
  image: ${SKYGVINS_IMAGE:-localhost/skygvins:latest}
  user: "10001:10001"
  read_only: true
  tmpfs: [/tmp]
  security_opt: [no-new-privileges:true]
  cap_drop: [ALL]

services:
  # One-shot: writes the two simulated datasets into the shared volume, then exits 0.
  sim:
    <<: *image
    command:
      - bash
      - -c
      - >-
        test -f /data/street02/dataset.yaml ||
        skygvins sim --scenario street02 --seed 1 --duration 120 --out /data/street02 --quiet &&
        test -f /data/street01/dataset.yaml ||
        skygvins sim --scenario street01 --seed 2 --duration 120 --out /data/street01 --quiet
    volumes:
      - datasets:/data
    network_mode: none

  server:
    <<: *image
    command: [skygvins-server, --config, /etc/skygvins/server.yaml]
    ports:
      - "127.0.0.1:8080:8080"   # published on the host's loopback only
    ipc: shareable
    shm_size: 256m
    volumes:
      - ./config/server.yaml:/etc/skygvins/server.yaml:ro
      - ../proto/qos/skygvins_qos.xml:/etc/skygvins/skygvins_qos.xml:ro
      - datasets:/data:ro        # estimator.rig_file: the simulated robots' sensor rig
    depends_on:
      sim: {condition: service_completed_successfully}
    secrets:
      - skygvins_token
    stop_signal: SIGTERM
    stop_grace_period: 5s      # the server stops within 2 s
    healthcheck:               # same as the image's HEALTHCHECK
      test: ["CMD", "/bin/bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /livez HTTP/1.0\\r\\n\\r\\n' >&3 && head -n1 <&3 | grep -q ' 200 '"]
      interval: 10s
      timeout: 3s
      start_period: 10s
      retries: 3
    deploy:
      resources:
        limits: {cpus: "2.0", memory: 2g}
    restart: unless-stopped

  robot-a:
    <<: *image
    command: [skygvins, replay, --dataset, /data/street02, --robot-id, robot-a, --loop, --domain, "42", --transport, shm+udp]
    network_mode: service:server
    ipc: service:server
    volumes:
      - datasets:/data:ro
      - ../proto/qos/skygvins_qos.xml:/etc/skygvins/skygvins_qos.xml:ro
    environment:
      FASTRTPS_DEFAULT_PROFILES_FILE: /etc/skygvins/skygvins_qos.xml   # QoS profiles; transports come from the flags
    depends_on:
      sim: {condition: service_completed_successfully}
      server: {condition: service_healthy}
    stop_grace_period: 5s
    restart: unless-stopped

  robot-b:
    <<: *image
    command: [skygvins, replay, --dataset, /data/street01, --robot-id, robot-b, --loop, --domain, "42", --transport, shm+udp]
    network_mode: service:server
    ipc: service:server
    volumes:
      - datasets:/data:ro
      - ../proto/qos/skygvins_qos.xml:/etc/skygvins/skygvins_qos.xml:ro
    environment:
      FASTRTPS_DEFAULT_PROFILES_FILE: /etc/skygvins/skygvins_qos.xml   # QoS profiles; transports come from the flags
    depends_on:
      sim: {condition: service_completed_successfully}
      server: {condition: service_healthy}
    stop_grace_period: 5s
    restart: unless-stopped

volumes:
  datasets: {}

secrets:
  skygvins_token:
    file: ./secrets/token        # not in git: create it (see top); mounted at /run/secrets/skygvins_token
