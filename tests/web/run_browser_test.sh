#!/usr/bin/env bash
# End-to-end dashboard test: the real skygvins-server serving web/, real `skygvins replay`
# publishing a simulated dataset over Fast DDS (shared memory / loopback UDP, random domain),
# and Debian's headless chromium driven by playwright-core (dashboard_test.mjs).
# Usage: run_browser_test.sh --server BIN --skygvins BIN --dataset DIR --out DIR [--robots N]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
robots=2
while [ $# -gt 0 ]; do
  case "$1" in
    --server) server="$2" ;;
    --skygvins) skygvins="$2" ;;
    --dataset) dataset="$2" ;;
    --out) out="$2" ;;
    --robots) robots="$2" ;;
    *) echo "run_browser_test: unknown option $1" >&2; exit 2 ;;
  esac
  shift 2
done
for v in server skygvins dataset out; do
  [ -n "${!v:-}" ] || { echo "run_browser_test: --$v is required" >&2; exit 2; }
done
[ -f "$dataset/dataset.yaml" ] || { echo "run_browser_test: no dataset at $dataset (fixture SIM_DATA)" >&2; exit 1; }
[ -x /usr/bin/chromium ] || { echo "run_browser_test: /usr/bin/chromium missing (scripts/deps/web.txt)" >&2; exit 1; }

# playwright-core from the committed lock file; it never downloads a browser.
if [ ! -d "$here/node_modules/playwright-core" ]; then
  (cd "$here" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error)
fi

mkdir -p "$out"
rm -f "$out"/*.png "$out"/summary.json
work="$(mktemp -d "${TMPDIR:-/tmp}/skygvins-web.XXXXXX")"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT

head -c 24 /dev/urandom | base64 | tr '+/' '-_' >"$work/token"
port="$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
domain=$(( (RANDOM % 200) + 1 ))
cat >"$work/server.yaml" <<EOF
http:
  host: 127.0.0.1
  port: $port
  threads: 12
  max_sse_clients: 4
  web_root: $repo/web
auth:
  token_file: $work/token
dds:
  domain_id: $domain
  transport: shm+udp
  interfaces: [127.0.0.1]
robots:
  max_robots: 8
estimator:
  rig_file: $dataset/dataset.yaml
log_level: info
EOF

"$server" --config "$work/server.yaml" >"$out/server.log" 2>&1 &
pids+=($!)
url="http://127.0.0.1:$port"
for _ in $(seq 1 100); do
  curl -fs -o /dev/null --max-time 1 "$url/readyz" && break
  kill -0 "${pids[0]}" 2>/dev/null || { cat "$out/server.log"; echo "run_browser_test: server exited" >&2; exit 1; }
  sleep 0.2
done
curl -fsS -o /dev/null --max-time 1 "$url/readyz" || { cat "$out/server.log"; echo "run_browser_test: server not ready" >&2; exit 1; }

ids=()
for i in $(seq 1 "$robots"); do
  id="robot-$i"
  ids+=("$id")
  "$skygvins" replay --dataset "$dataset" --robot-id "$id" --loop --domain "$domain" --transport shm+udp --quiet >"$out/replay-$id.log" 2>&1 &
  pids+=($!)
done
# Every robot has a pose before the browser starts (the test itself checks it stays live).
for id in "${ids[@]}"; do
  for _ in $(seq 1 150); do
    curl -fs -o /dev/null --max-time 1 -H "Authorization: Bearer $(cat "$work/token")" "$url/v1/robots/$id/pose" && break
    sleep 0.2
  done
done

robot_list="$(IFS=,; echo "${ids[*]}")"
rc=0
node "$here/dashboard_test.mjs" --url "$url" --token-file "$work/token" --robots "$robot_list" --out "$out" || rc=$?
# Artifacts for a post-mortem: each robot's health (rejection reasons, queue depths) and /metrics.
for id in "${ids[@]}"; do
  curl -fsS --max-time 2 -H "Authorization: Bearer $(cat "$work/token")" "$url/v1/robots/$id/health" >"$out/health-$id.json" 2>/dev/null || true
done
curl -fsS --max-time 2 -H "Authorization: Bearer $(cat "$work/token")" "$url/metrics" >"$out/metrics.txt" 2>/dev/null || true
exit "$rc"
