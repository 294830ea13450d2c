#!/usr/bin/env bash
# VIO accuracy/speed bench: simulates 5-minute street01/street03/bridge01 runs (and extra
# seeds not used by the tests), runs vio_run on each and prints ATE (% of distance), resets
# and per-frame time median/p99 plus the real-time factor. Usage (from the repo root):
#   bench/vio/run_vio_bench.sh [BUILD_DIR=build] [DURATION_S=300] [SEEDS="1 7"]
# A short smoke run: bench/vio/run_vio_bench.sh build 20 1
set -euo pipefail
BUILD=${1:-build}
DURATION=${2:-300}
SEEDS=${3:-"1 7"}
OUT=${BUILD}/bench_vio
mkdir -p "${OUT}"
for seed in ${SEEDS}; do
  for scenario in street01 street03 bridge01; do
    dir=${OUT}/${scenario}_s${seed}_${DURATION}s
    if [ ! -f "${dir}/dataset.yaml" ]; then
      "${BUILD}/tools/skygvins/skygvins" sim --scenario "${scenario}" --seed "${seed}" --duration "${DURATION}" \
        --no-gnss --no-sky --quiet --out "${dir}"
    fi
    echo "== ${scenario} seed ${seed} (${DURATION} s)"
    "${BUILD}/bench/vio/vio_run" --dataset "${dir}" --out "${dir}/vio_est.tum" --timing "${dir}/vio_timing.csv"
  done
done
