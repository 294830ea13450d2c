#!/usr/bin/env bash
# Deployment test (slow; `make deploy-test`). Really builds deploy/Dockerfile and runs it here,
# without a Docker engine or a registry:
#   1. installs podman/runc/debootstrap/docker-compose/kubectl if missing (tests/deploy/install.sh)
#   2. validates deploy/compose.yaml (`docker-compose config`) and renders deploy/k8s (kustomize),
#      checking the manifests carry probes, limits, the token Secret and a non-root user
#   3. makes a Debian bookworm base image with debootstrap + `podman import` (cached)
#   4. builds the image with podman (runc, lowered nofile/nproc ulimits; a compiler cache kept
#      between runs is mounted into the build stage)
#   5. simulates a dataset inside the image, starts the server container (the committed
#      deploy/config/server.yaml with only host, port and DDS domain changed: 127.0.0.1, a free
#      port, a random domain) and a replay container on host networking sharing the server's IPC
#      namespace (Fast DDS shared memory), waits for /readyz, reads a pose with the image's
#      skygvins-cli, runs the image's HEALTHCHECK, checks the token never appears in the logs
#   6. stops both with SIGTERM and checks they exit 0 well before the stop timeout.
# Usage: tests/deploy/run.sh [BUILD_DIR]   (BUILD_DIR unused but accepted, as `make deploy-test` passes it)
# Env: SKYGVINS_IMAGE (default localhost/skygvins:latest), SKYGVINS_DEPLOY_KEEP=1 keeps the work dir.
set -euo pipefail
repo="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$repo"
image="${SKYGVINS_IMAGE:-localhost/skygvins:latest}"
base_image="localhost/skygvins-base:bookworm"
t_start=$(date +%s)
passed=0
failed=0
phase() { echo "== deploy-test [$(( $(date +%s) - t_start )) s] $*"; }
ok() { echo "ok   $*"; passed=$((passed + 1)); }
fail() { echo "FAIL $*"; failed=$((failed + 1)); }
die() { fail "$*"; finish; }
finish() {
  echo "deploy-test: total $(( $(date +%s) - t_start )) s"
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ] && exit 0 || exit 1
}
# Containers: runc (crun is not installed), ulimits lower than the host's hard limits.
run_opts=(--runtime runc --ulimit nofile=4096:4096 --ulimit nproc=4096:4096)
# One-off and helper containers run without the image's HEALTHCHECK: podman would try to start a
# systemd timer for it, and there is no systemd here (the server's check is run by hand below).
no_hc=(--no-healthcheck)

phase "install"
"$repo/tests/deploy/install.sh"

phase "static checks"
if docker-compose -f deploy/compose.yaml config -q; then ok "docker-compose config: deploy/compose.yaml is valid"; else fail "docker-compose config"; fi
services="$(docker-compose -f deploy/compose.yaml config --services | sort | tr '\n' ' ')"
[ "$services" = "robot-a robot-b server sim " ] && ok "compose services: $services" || fail "compose services: $services"
if rendered="$(kubectl kustomize deploy/k8s)"; then
  ok "kustomize renders deploy/k8s"
  if python3 - "$rendered" <<'PY'
import sys, yaml
docs = {d["kind"]: d for d in yaml.safe_load_all(sys.argv[1]) if d}
need = {"Deployment", "Service", "ConfigMap", "Secret", "Namespace"}
assert need <= docs.keys(), f"missing kinds: {need - docs.keys()}"
pod = docs["Deployment"]["spec"]["template"]["spec"]
c = pod["containers"][0]
assert c["livenessProbe"]["httpGet"]["path"] == "/livez", "liveness probe must hit /livez"
assert c["readinessProbe"]["httpGet"]["path"] == "/readyz", "readiness probe must hit /readyz"
assert c["resources"]["limits"]["cpu"] and c["resources"]["limits"]["memory"], "resource limits"
assert pod["securityContext"]["runAsNonRoot"] is True, "non-root"
vols = {v["name"]: v for v in pod["volumes"]}
assert any(v.get("secret", {}).get("secretName") == docs["Secret"]["metadata"]["name"] for v in vols.values()), "token Secret mounted"
assert any(v.get("configMap", {}).get("name") == docs["ConfigMap"]["metadata"]["name"] for v in vols.values()), "ConfigMap mounted"
assert any(v.get("emptyDir", {}).get("medium") == "Memory" for v in vols.values()), "/dev/shm for Fast DDS"
svc = docs["Service"]["spec"]
assert svc["selector"].items() <= docs["Deployment"]["spec"]["template"]["metadata"]["labels"].items(), "Service selects the pods"
PY
  then ok "k8s manifests: probes, limits, non-root, Secret, ConfigMap, /dev/shm, Service selector"; else fail "k8s manifest checks"; fi
else
  fail "kubectl kustomize deploy/k8s"
fi

phase "base image"
"$repo/tests/deploy/make_base_image.sh" "$base_image" || die "base image"

phase "image build"
if [ "${SKYGVINS_DEPLOY_SKIP_BUILD:-0}" = 1 ] && podman image exists "$image"; then
  echo "SKYGVINS_DEPLOY_SKIP_BUILD=1: using the existing $image (not rebuilt)"
else
build_opts=(--format docker --network host --build-arg BASE_IMAGE="$base_image" --build-arg JOBS=2)
# Compiler cache: by default the host's own ccache, mounted read-write into the build stage. The
# build stage keeps the sources at /src with ccache base_dir=/src, so its command lines carry only
# paths relative to the build directory: its entries do not depend on where this checkout lives
# (CI clones elsewhere), and they equal the host's when the host's base_dir covers its checkout.
# It mirrors the build directory's name, the host's hash_dir/compiler_check and locale, and installs
# the same Debian gcc-12, so it hits what the host's `make test` compiled, provided the headers are
# the same too: every -dev package (libc6-dev, linux-libc-dev, libssl-dev, ...) at the host's
# version. A host that lags behind Debian's security updates misses (the drift is printed after
# the build); misses are never wrong hits, and the image's own entries still make its rebuilds
# fast. SKYGVINS_IMAGE_CCACHE=DIR uses another cache (an empty one measures a cold build). The
# cache is used only while building; the image never refers to it.
ccache_dir="${SKYGVINS_IMAGE_CCACHE:-$(ccache -k cache_dir 2>/dev/null || echo "$HOME/.cache/skygvins-image-ccache")}"
mkdir -p "$ccache_dir" && build_opts+=(-v "$ccache_dir:/ccache")
build_dir="${1:-build}"
case "$build_dir" in
  /*) build_dir="$(realpath -m --relative-to="$repo" "$build_dir")" ;;
esac
case "$build_dir" in ..*|"") build_dir=build ;; esac   # outside the checkout: any name works
build_opts+=(--build-arg SRC_DIR=/src --build-arg BUILD_DIR="$build_dir" --build-arg HOST_CCACHE_BASE_DIR=auto
  --build-arg HOST_CCACHE_HASH_DIR="$(ccache -k hash_dir 2>/dev/null || echo true)"
  --build-arg HOST_CCACHE_COMPILER_CHECK="$(ccache -k compiler_check 2>/dev/null || echo mtime)")
locale_env=""   # ccache hashes these (see deploy/Dockerfile)
for v in LANG LC_ALL LC_CTYPE LC_MESSAGES; do [ -z "${!v+x}" ] || locale_env+="$v=${!v} "; done
build_opts+=(--build-arg HOST_LOCALE="$locale_env")
host_base="$(ccache -k base_dir 2>/dev/null || true)"
case "$repo/" in
  "${host_base:-/nonexistent}"/*) ;;
  *) echo "note: the host's ccache base_dir (${host_base:-unset}) does not cover $repo: the host's entries cannot hit, only the image's own" ;;
esac
echo "image build: ccache $ccache_dir, source $repo (at /src in the build stage), build dir $build_dir, locale: ${locale_env:-none}"
t_build=$(date +%s)
podman image rm "$image" >/dev/null 2>&1 || true   # untag an older build (its layers stay cached)
# (podman build has been seen to exit 0 when it was stopped by a signal: the image must exist too.)
if podman build "${run_opts[@]}" "${build_opts[@]}" -f deploy/Dockerfile -t "$image" . >"${TMPDIR:-/tmp}/skygvins-deploy-build.log" 2>&1 \
   && podman image exists "$image"; then
  ok "image $image built in $(( $(date +%s) - t_build )) s ($(podman image inspect --format '{{.Size}}' "$image" | awk '{printf "%.0f MB", $1/1e6}'))"
else
  tail -40 "${TMPDIR:-/tmp}/skygvins-deploy-build.log"
  die "podman build (log ${TMPDIR:-/tmp}/skygvins-deploy-build.log)"
fi
grep -E '^(runtime|compile|ccache): ' "${TMPDIR:-/tmp}/skygvins-deploy-build.log" || true
# Hits on the host's cache need the same compiler and the same headers: name the packages whose
# versions differ between the build stage and this host (each one turns its includers into misses).
drift="$(sed -n 's/^build-package: //p' "${TMPDIR:-/tmp}/skygvins-deploy-build.log" | sort -u \
  | join - <(dpkg-query -W -f '${Package}:${Architecture} ${Version}\n' | sort -u) -a1 -e absent -o 0,1.2,2.2 \
  | awk '$2 != $3 {printf "%s (image %s, host %s) ", $1, $2, $3}')"
echo "build stage vs host, compiler and -dev packages: ${drift:-identical (host ccache entries can hit)}"
fi
user="$(podman image inspect --format '{{.Config.User}}' "$image")"
[ "${user%%:*}" = "10001" ] && ok "image runs as non-root user $user" || fail "image user is '$user'"
hc="$(podman image inspect --format '{{json .Config.Healthcheck}}' "$image")"
echo "$hc" | grep -q '/livez' && ok "image HEALTHCHECK probes /livez" || fail "image HEALTHCHECK: $hc"

phase "run server and replay"
work="$(mktemp -d /tmp/skygvins-deploy.XXXXXX)"
tag="skygvins-deploy-$$"
cleanup() {
  # One by one, replay first (it uses the server's IPC namespace). (`podman rm -f -t 0 A B` was
  # seen to return 0 and remove nothing here.)
  for c in "$tag-replay" "$tag-server"; do
    if podman container exists "$c"; then podman rm -f "$c" >/dev/null 2>&1 || echo "could not remove container $c" >&2; fi
  done
  if [ "${SKYGVINS_DEPLOY_KEEP:-0}" = 1 ]; then echo "work dir kept: $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT
mkdir -p "$work/data"
chmod 0777 "$work/data"   # the containers' uid 10001 writes the dataset
token="$(head -c 18 /dev/urandom | base64 | tr '+/' '-_')"
printf '%s\n' "$token" >"$work/token"
chmod 0444 "$work/token"
port="$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
domain=$(( (RANDOM % 200) + 1 ))
sed -e "s/^\(  host:\).*/\1 127.0.0.1/" -e "s/^\(  port:\).*/\1 $port/" -e "s/^\(  domain_id:\).*/\1 $domain/" \
  deploy/config/server.yaml >"$work/server.yaml"
grep -q "port: $port" "$work/server.yaml" && grep -q "host: 127.0.0.1" "$work/server.yaml" || die "could not adapt deploy/config/server.yaml"
chmod 0644 "$work/server.yaml"

t_sim=$(date +%s)
if podman run --rm "${run_opts[@]}" "${no_hc[@]}" --network none -v "$work/data:/data" "$image" \
     skygvins sim --scenario street02 --seed 7 --duration 40 --out /data/street02 --quiet >"$work/sim.log" 2>&1; then
  ok "skygvins sim in the image wrote a dataset in $(( $(date +%s) - t_sim )) s"
else
  cat "$work/sim.log"; die "skygvins sim in the image"
fi

# The committed configurations, exactly as compose and Kubernetes mount them, pass the server's
# own validation (`--check`: every key, ranges, the token file).
printf '%s\n' "$token" >"$work/k8s-token"; chmod 0444 "$work/k8s-token"
python3 -c 'import sys, yaml; print(yaml.safe_load(sys.stdin)["data"]["server.yaml"], end="")' \
  <deploy/k8s/configmap.yaml >"$work/k8s-server.yaml"
chmod 0644 "$work/k8s-server.yaml"
if podman run --rm "${run_opts[@]}" "${no_hc[@]}" --network none -v "$repo/deploy/config/server.yaml:/etc/skygvins/server.yaml:ro" \
     -v "$work/data:/data:ro" \
     -v "$repo/proto/qos/skygvins_qos.xml:/etc/skygvins/skygvins_qos.xml:ro" -v "$work/token:/run/secrets/skygvins_token:ro" \
     "$image" skygvins-server --config /etc/skygvins/server.yaml --check >"$work/check.log" 2>&1; then
  ok "deploy/config/server.yaml passes skygvins-server --check"
else cat "$work/check.log"; fail "deploy/config/server.yaml rejected by skygvins-server --check"; fi
if podman run --rm "${run_opts[@]}" "${no_hc[@]}" --network none -v "$work/k8s-server.yaml:/etc/skygvins/server.yaml:ro" \
     -v "$work/k8s-token:/run/secrets/skygvins/token:ro" \
     "$image" skygvins-server --config /etc/skygvins/server.yaml --check >"$work/check.log" 2>&1; then
  ok "k8s ConfigMap server.yaml passes skygvins-server --check"
else cat "$work/check.log"; fail "k8s ConfigMap server.yaml rejected by skygvins-server --check"; fi

t_srv=$(date +%s%N)
podman run -d --name "$tag-server" "${run_opts[@]}" --network host --ipc shareable --shm-size 256m \
  --read-only --health-interval disable -e SKYGVINS_PORT="$port" \
  -v "$work/server.yaml:/etc/skygvins/server.yaml:ro" \
  -v "$repo/proto/qos/skygvins_qos.xml:/etc/skygvins/skygvins_qos.xml:ro" \
  -v "$work/token:/run/secrets/skygvins_token:ro" -v "$work/data:/data:ro" \
  "$image" skygvins-server --config /etc/skygvins/server.yaml >/dev/null 2>"$work/podman-server.err" \
  || { cat "$work/podman-server.err"; die "server container did not start"; }
url="http://127.0.0.1:$port"
ready=0
for _ in $(seq 1 120); do
  if curl -fs -o /dev/null --max-time 1 "$url/readyz"; then ready=1; break; fi
  if [ "$(podman inspect --format '{{.State.Running}}' "$tag-server")" != true ]; then break; fi
  sleep 0.25
done
if [ $ready = 1 ]; then ok "server container ready on $url (/readyz 200) $(( ($(date +%s%N) - t_srv) / 1000000 )) ms after podman run"; else podman logs "$tag-server" | tail -30; die "server never became ready"; fi
code="$(curl -s -o /dev/null -w '%{http_code}' "$url/v1/robots")"
[ "$code" = 401 ] && ok "API without token: 401" || fail "API without token: $code"

podman run -d --name "$tag-replay" "${run_opts[@]}" "${no_hc[@]}" --network host --ipc "container:$tag-server" --read-only \
  -v "$work/data:/data:ro" \
  -v "$repo/proto/qos/skygvins_qos.xml:/etc/skygvins/skygvins_qos.xml:ro" \
  "$image" skygvins replay --dataset /data/street02 --robot-id robot-a --loop --domain "$domain" --transport shm+udp --quiet >/dev/null \
  || die "replay container did not start"

# A pose the estimator marks valid (the first answers come while it is still initializing).
pose=""
t_pose=$(date +%s)
for _ in $(seq 1 90); do
  if pose="$(podman run --rm "${run_opts[@]}" "${no_hc[@]}" --network host -v "$work/token:/run/secrets/skygvins_token:ro" "$image" \
               skygvins-cli pose robot-a --server "$url" --token-file /run/secrets/skygvins_token --json 2>"$work/cli.err")" \
     && python3 -c 'import json, sys; p = json.loads(sys.argv[1]); sys.exit(0 if p.get("valid") is True and p.get("t_ns", 0) > 0 else 1)' "$pose" 2>/dev/null
  then break; fi
  sleep 1
done
if [ -n "$pose" ] && python3 -c 'import json, sys; sys.exit(0 if json.loads(sys.argv[1]).get("valid") is True else 1)' "$pose" 2>/dev/null; then
  ok "skygvins-cli in the image read a valid pose of robot-a ($(( $(date +%s) - t_pose )) s after the replay started)"
  python3 -c 'import json, sys; p = json.loads(sys.argv[1]); print("     " + ", ".join(f"{k}={p[k]}" for k in ("robot_id", "t_ns", "state", "valid", "quality", "lla") if k in p))' "$pose"
else
  echo "last answer: ${pose:-none}"; cat "$work/cli.err"; podman logs "$tag-replay" 2>&1 | tail -20
  fail "no valid pose for robot-a through skygvins-cli"
fi

# `podman healthcheck run` runs the image's HEALTHCHECK command in the container: exit 0 = healthy.
if hc_out="$(podman healthcheck run "$tag-server" 2>&1)"; then ok "image HEALTHCHECK (/livez over /dev/tcp): healthy"
else fail "image HEALTHCHECK not healthy: $hc_out"; fi
if podman logs "$tag-server" 2>&1 | grep -qF "$token"; then fail "the token appears in the server log"; else ok "token not in the server log"; fi

phase "SIGTERM"
for c in replay server; do
  t0=$(date +%s%N)
  # STOPSIGNAL SIGTERM; SIGKILL only after 10 s. (stderr: podman's complaint that it has no
  # systemd to remove a healthcheck timer from; shown only if the check fails.)
  podman stop -t 10 "$tag-$c" >/dev/null 2>"$work/stop-$c.err"
  ms=$(( ($(date +%s%N) - t0) / 1000000 ))
  rc="$(podman inspect --format '{{.State.ExitCode}}' "$tag-$c")"
  if [ "$rc" = 0 ] && [ "$ms" -lt 5000 ]; then ok "$c: SIGTERM -> exit 0 in $ms ms"
  else cat "$work/stop-$c.err"; podman logs "$tag-$c" 2>&1 | tail -10; fail "$c: SIGTERM -> exit code $rc after $ms ms"; fi
done
finish
