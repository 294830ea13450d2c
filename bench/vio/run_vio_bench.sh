#!/usr/bin/env bash
# VIO accuracy/speed bench (issue 5): simulates street01, street03 and bridge01 (default 5 minutes
# each) on seed 1 and on a seed no test uses, runs vio_run on each and prints, per run and as a
# table: ATE RMSE (SE3 and Sim3 alignment) as % of the distance travelled, re-initializations,
# per-frame solve time median/p99 and the speed against real time (CPU time of the run, one core).
# Usage (from the repo root):
#   bench/vio/run_vio_bench.sh [BUILD_DIR=build] [DURATION_S=300] [SEEDS="1 90210"]
# Datasets are cached in BUILD_DIR/bench_vio/<scenario>_s<seed>_<duration>s (delete to regenerate).
# A short smoke run (ctest bench_vio.smoke): bench/vio/run_vio_bench.sh build 20 1
set -euo pipefail
BUILD=${1:-build}
DURATION=${2:-300}
SEEDS=${3:-"1 90210"}  # 90210: not used by any test or fixture in the repo
OUT=${BENCH_VIO_OUT:-${BUILD}/bench_vio}  # output folder (env BENCH_VIO_OUT)
SKYGVINS=${BUILD}/tools/skygvins/skygvins
VIO_RUN=${BUILD}/bench/vio/vio_run
for exe in "${SKYGVINS}" "${VIO_RUN}"; do
  [ -x "${exe}" ] || { echo "run_vio_bench.sh: ${exe} not built" >&2; exit 2; }
done
mkdir -p "${OUT}"
summary=${OUT}/summary_${DURATION}s.txt
: > "${summary}"
for seed in ${SEEDS}; do
  for scenario in street01 street03 bridge01; do
    dir=${OUT}/${scenario}_s${seed}_${DURATION}s
    if [ ! -f "${dir}/dataset.yaml" ]; then
      "${SKYGVINS}" sim --scenario "${scenario}" --seed "${seed}" --duration "${DURATION}" \
        --no-gnss --no-sky --quiet --out "${dir}"
    fi
    echo "== ${scenario} seed ${seed} (${DURATION} s)"
    log=${dir}/vio_run.log
    "${VIO_RUN}" --dataset "${dir}" --out "${dir}/vio_est.tum" --timing "${dir}/vio_timing.csv" | tee "${log}"
    # One summary row from vio_run's report lines.
    awk -v sc="${scenario}" -v seed="${seed}" '
      /^ATE se3/ { se3 = $3; sim3 = $6; path = $0; sub(/.*path /, "", path); sub(/ m.*/, "", path) }
      /^resets/ { resets = $2; sub(/[:,]/, "", resets) }
      /^solve cpu/ { med = $5; p99 = $7 }
      /^speed:/ { speed = $2 }
      END {
        if (path == "" || path + 0 <= 0) { printf "%-9s %6s  (no trajectory)\n", sc, seed; exit }
        printf "%-9s %6s %8.1f %9.3f %9.3f %7s %8s %8s %8s\n", sc, seed, path, 100 * se3 / path, 100 * sim3 / path,
               resets, med, p99, speed
      }' "${log}" >> "${summary}"
  done
done
echo
echo "VIO bench, ${DURATION} s per run (ATE RMSE as % of distance travelled; issue 5 target <= 0.5 %, no re-init,"
echo ">= 5x real time on one core)"
printf "%-9s %6s %8s %9s %9s %7s %8s %8s %8s\n" scenario seed path_m "ate_se3%" "ate_sim3%" resets \
  "solve_ms" "p99_ms" "speed_x"
cat "${summary}"
