#!/usr/bin/env bash
# `make demo`: simulate a street dataset, start skygvins-server on 127.0.0.1, replay the simulated
# robot over DDS (shared memory, random domain), print live poses, satellites and health with
# skygvins-cli, then stop everything cleanly. Needs nothing outside the build directory.
set -euo pipefail
build="${1:-build}"
seconds="${DEMO_SECONDS:-20}"
skygvins="$build/tools/skygvins/skygvins"
server="$build/server/skygvins-server"
cli="$build/client_sdk/skygvins-cli"
for b in "$skygvins" "$server" "$cli"; do
  [[ -x "$b" ]] || { echo "demo: missing $b (run 'make build')" >&2; exit 1; }
done
work="$(mktemp -d -t skygvins-demo.XXXXXX)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT INT TERM

echo "== simulating 40 s of street01 (urban canyon) into $work/data"
"$skygvins" sim --scenario street01 --seed 1 --duration 40 --out "$work/data" --quiet

token="$(head -c 16 /dev/urandom | od -An -tx1 | tr -d ' \n')"
printf '%s\n' "$token" > "$work/token"
chmod 600 "$work/token"
domain=$(( (RANDOM % 200) + 1 ))
cat > "$work/server.yaml" <<YAML
http: {host: 127.0.0.1, port: 0}
auth: {token_file: $work/token}
dds: {domain_id: $domain, transport: shm}
robots: {max_robots: 4, stale_after_s: 2.0}
estimator: {mode: skygvins, rig_file: $work/data/dataset.yaml}
YAML

echo "== starting skygvins-server (DDS domain $domain, shared memory only)"
coproc SERVER { exec "$server" --config "$work/server.yaml" 2> "$work/server.log"; }
pids+=("$SERVER_PID")
read -r -t 30 line <&"${SERVER[0]}" || { echo "demo: server did not start:"; cat "$work/server.log"; exit 1; }
url="${line##* }"
echo "   $line"

echo "== replaying the simulated robot 'demo-robot' over DDS"
"$skygvins" replay --dataset "$work/data" --robot-id demo-robot --domain "$domain" --transport shm \
  --duration 38 --quiet > "$work/replay.log" 2>&1 &
pids+=("$!")

echo "== live poses (skygvins-cli pose demo-robot), ${seconds} s"
for ((i = 0; i < seconds; i++)); do
  sleep 1
  "$cli" pose demo-robot --server "$url" --token-file "$work/token" 2>&1 || true
done
echo "== satellites"
"$cli" satellites demo-robot --server "$url" --token-file "$work/token" || true
echo "== health"
"$cli" health --server "$url" --token-file "$work/token" || true

echo "== stopping"
kill -TERM "${pids[1]}" 2>/dev/null || true
wait "${pids[1]}" 2>/dev/null || true
start=$(date +%s%N)
kill -TERM "$SERVER_PID"
wait "$SERVER_PID" && rc=0 || rc=$?
echo "   server exited with $rc after $(( ($(date +%s%N) - start) / 1000000 )) ms"
pids=()
exit "$rc"
