#!/usr/bin/env bash
# Times `skygvins sim` on one scenario (default: a 10-minute street01, the issue's target being
# < 2 min of CPU on one core) and reports CPU and wall time, the real-time factor (simulated
# seconds per CPU second) and the share of the sky renderer (same run repeated with --no-sky).
#   bench/sim/run_bench.sh --skygvins build/tools/skygvins/skygvins [--scenario street01]
#                          [--duration 600] [--seed 1] [--out DIR] [--keep]
set -euo pipefail
skygvins="" scenario=street01 duration=600 seed=1 out="" keep=0
while [ $# -gt 0 ]; do
  case "$1" in
    --skygvins) skygvins="$2"; shift 2 ;;
    --scenario) scenario="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --keep) keep=1; shift ;;
    *) echo "run_bench.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
[ -x "$skygvins" ] || { echo "run_bench.sh: --skygvins must name the built skygvins binary" >&2; exit 2; }
[ -n "$out" ] || out="$(mktemp -d /tmp/skygvins_bench_sim.XXXXXX)"
mkdir -p "$out"

# Runs one simulation; prints "wall user sys" in seconds.
run() {
  local dir="$1"; shift
  local tf="$out/time.txt"
  # GNU time if present, else bash's times builtin around a subshell.
  if [ -x /usr/bin/time ]; then
    /usr/bin/time -f "%e %U %S" -o "$tf" "$skygvins" sim --scenario "$scenario" --seed "$seed" \
      --duration "$duration" --out "$dir" --quiet "$@"
    cat "$tf"
  else
    local t0 t1; t0=$(date +%s.%N)
    ( "$skygvins" sim --scenario "$scenario" --seed "$seed" --duration "$duration" --out "$dir" --quiet "$@" )
    t1=$(date +%s.%N)
    echo "$(echo "$t1 - $t0" | bc) 0 0"
  fi
}

read -r wall user sys < <(run "$out/full")
read -r wall_ns user_ns sys_ns < <(run "$out/nosky" --no-sky)
size=$(du -sm "$out/full" | cut -f1)
awk -v d="$duration" -v s="$scenario" -v w="$wall" -v u="$user" -v y="$sys" -v w2="$wall_ns" -v u2="$user_ns" \
    -v y2="$sys_ns" -v mb="$size" 'BEGIN {
  cpu = u + y; cpu2 = u2 + y2;
  printf "sim %s %d s: wall %.1f s, cpu %.1f s (user %.1f, sys %.1f), output %d MB\n", s, d, w, cpu, u, y, mb;
  printf "  without sky images: cpu %.1f s -> sky rendering is %.0f%% of the cpu time\n", cpu2, (cpu > 0 ? 100 * (cpu - cpu2) / cpu : 0);
  printf "  realtime factor (simulated s per cpu s): %.1f\n", (cpu > 0 ? d / cpu : 0);
  target = 120.0 * d / 600.0;
  printf "  target: %.0f s cpu for %d s (2 min per 10 min) -> ratio cpu/target %.2f (%s)\n", target, d, cpu / target,
         cpu <= target ? "met" : "NOT met";
}'
[ "$keep" = 1 ] || rm -rf "$out"
