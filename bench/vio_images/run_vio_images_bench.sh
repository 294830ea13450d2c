#!/usr/bin/env bash
# VIO from rendered images vs from the simulator's tracks (issue 5: "run from images ... within 2x the
# tracks' ATE"). For each scenario and seed: simulates once with --forward-images (the tracks in the
# same folder are byte-identical to a run without images), runs bench/vio/vio_run (tracks) and
# bench/vio_images/vio_images_run (images through VioEstimator::AddImage) on it, and prints ATE SE3 as
# % of the distance travelled for both, the ratio images/tracks, resets and speed.
# Usage (from the repo root):
#   bench/vio_images/run_vio_images_bench.sh [BUILD_DIR=build] [DURATION_S=300] [SEEDS="1 90210"] [SCENARIOS]
# Datasets are cached in ${BENCH_VIO_IMAGES_OUT:-BUILD_DIR/bench_vio_images}/<scenario>_s<seed>_<duration>s
# (about 150 kB per frame: a 300 s run at 10 Hz is ~0.5 GB; delete to regenerate).
# Smoke run (ctest bench_vio_images.smoke): bench/vio_images/run_vio_images_bench.sh build 12 1 street01
# Front-end options for the image runs: env VIO_IMAGES_ARGS (default "--front-end klt_window=15
# --front-end reference_mode=2": a 15 px KLT window drifts less than VINS-Mono's 21 px on the rendered
# road patches, whose perspective changes 5-10 % per frame, and the affine reference-patch refinement
# (FrontEndOptions::reference_mode) stops the frame-to-frame drift from adding up; set
# VIO_IMAGES_ARGS="" for the estimator's defaults).
set -euo pipefail
BUILD=${1:-build}
DURATION=${2:-300}
SEEDS=${3:-"1 90210"}
SCENARIOS=${4:-"street01 street03 bridge01"}
OUT=${BENCH_VIO_IMAGES_OUT:-${BUILD}/bench_vio_images}
IMAGES_ARGS=${VIO_IMAGES_ARGS---front-end klt_window=15 --front-end reference_mode=2}
SKYGVINS=${BUILD}/tools/skygvins/skygvins
VIO_RUN=${BUILD}/bench/vio/vio_run
VIO_IMAGES_RUN=${BUILD}/bench/vio_images/vio_images_run
for exe in "${SKYGVINS}" "${VIO_RUN}" "${VIO_IMAGES_RUN}"; do
  [ -x "${exe}" ] || { echo "run_vio_images_bench.sh: ${exe} not built" >&2; exit 2; }
done
mkdir -p "${OUT}"
summary=${OUT}/summary_${DURATION}s_$(echo ${SEEDS} ${SCENARIOS} | tr ' ' '_').txt  # one per invocation
: > "${summary}"
# One line "se3% resets speed" from a vio_run / vio_images_run log.
row() {
  awk '
    /^ATE se3/ { se3 = $3; path = $0; sub(/.*path /, "", path); sub(/ m.*/, "", path) }
    /^resets/ { resets = $2; sub(/[:,]/, "", resets) }
    /^speed:/ { speed = $2 }
    END {
      if (path == "" || path + 0 <= 0) { print "nan nan nan nan"; exit }
      printf "%.1f %.3f %s %s\n", path, 100 * se3 / path, resets, speed
    }' "$1"
}
for seed in ${SEEDS}; do
  for scenario in ${SCENARIOS}; do
    dir=${OUT}/${scenario}_s${seed}_${DURATION}s
    if [ ! -f "${dir}/cam0/data.csv" ]; then
      rm -rf "${dir}"
      "${SKYGVINS}" sim --scenario "${scenario}" --seed "${seed}" --duration "${DURATION}" \
        --no-gnss --no-sky --forward-images --out "${dir}" 2>&1 | grep -E "forward images|error" || true
    fi
    echo "== ${scenario} seed ${seed} (${DURATION} s): tracks"
    "${VIO_RUN}" --dataset "${dir}" --out "${dir}/vio_tracks.tum" --timing "${dir}/vio_tracks_timing.csv" \
      | tee "${dir}/vio_tracks.log"
    echo "== ${scenario} seed ${seed} (${DURATION} s): images"
    # shellcheck disable=SC2086  # IMAGES_ARGS is a list of arguments
    "${VIO_IMAGES_RUN}" --dataset "${dir}" --out "${dir}/vio_images.tum" --timing "${dir}/vio_images_timing.csv" \
      ${IMAGES_ARGS} | tee "${dir}/vio_images.log"
    read -r path t_ate t_res t_speed < <(row "${dir}/vio_tracks.log")
    read -r _ i_ate i_res i_speed < <(row "${dir}/vio_images.log")
    ratio=$(awk -v a="${i_ate}" -v b="${t_ate}" 'BEGIN { if (b + 0 > 0) printf "%.2f", a / b; else print "nan" }')
    printf "%-9s %6s %8s %9s %9s %6s %7s %7s %8s %8s\n" "${scenario}" "${seed}" "${path}" "${t_ate}" "${i_ate}" \
      "${ratio}" "${t_res}" "${i_res}" "${t_speed}" "${i_speed}" >> "${summary}"
  done
done
echo
echo "VIO from rendered images vs from tracks, ${DURATION} s per run (ATE RMSE SE3 as % of distance; issue 5: images <= 2x tracks)"
echo "image runs: vio_images_run ${IMAGES_ARGS}"
printf "%-9s %6s %8s %9s %9s %6s %7s %7s %8s %8s\n" scenario seed path_m "tracks%" "images%" ratio \
  "res_trk" "res_img" "speed_t" "speed_i"
cat "${summary}"
