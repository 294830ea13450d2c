#!/usr/bin/env bash
# ctest vio_images.images_vs_tracks (issue 5: "run from images ... within 2x the tracks' ATE"), short
# version of bench/vio_images/run_vio_images_bench.sh through `skygvins run`: simulates street01 seed 1
# for DURATION_S with rendered forward images (cached in OUT_DIR), runs `skygvins run --mode vio` once
# from the feature tracks and once with --images (the estimator's own front end on the PNGs), scores
# both with `skygvins eval --align se3` and fails unless the image run's ATE RMSE is within 2x the
# tracks' and it published at least 80 % as many poses.
# Usage: images_vs_tracks_test.sh BUILD_DIR OUT_DIR [DURATION_S=30]
set -euo pipefail
BUILD=$1
OUT=$2
DURATION=${3:-30}
SKYGVINS=${BUILD}/tools/skygvins/skygvins
[ -x "${SKYGVINS}" ] || { echo "images_vs_tracks_test.sh: ${SKYGVINS} not built" >&2; exit 2; }
dir=${OUT}/street01_s1_${DURATION}s
if [ ! -f "${dir}/cam0/data.csv" ]; then
  rm -rf "${dir}"
  mkdir -p "${OUT}"
  "${SKYGVINS}" sim --scenario street01 --seed 1 --duration "${DURATION}" --no-gnss --no-sky --forward-images \
    --out "${dir}" > "${OUT}/sim.log" 2>&1 || { cat "${OUT}/sim.log"; exit 1; }
fi
ate() {  # ATE RMSE (m) of an estimate against the truth, SE3-aligned; "nan" if eval fails
  "${SKYGVINS}" eval --gt "${dir}/groundtruth.tum" --est "$1" --align se3 2>/dev/null |
    awk '$1 == "ATE" && $2 == "rmse" { print $3; found = 1 } END { if (!found) print "nan" }'
}
"${SKYGVINS}" run --dataset "${dir}" --mode vio --out "${dir}/vio_tracks.tum" --quiet
"${SKYGVINS}" run --dataset "${dir}" --mode vio --images --out "${dir}/vio_images.tum" --quiet
t_ate=$(ate "${dir}/vio_tracks.tum")
i_ate=$(ate "${dir}/vio_images.tum")
t_n=$(grep -vc '^#' "${dir}/vio_tracks.tum" || true)
i_n=$(grep -vc '^#' "${dir}/vio_images.tum" || true)
echo "street01 seed 1, ${DURATION} s: ATE se3 tracks ${t_ate} m (${t_n} poses), images ${i_ate} m (${i_n} poses)"
awk -v t="${t_ate}" -v i="${i_ate}" -v tn="${t_n}" -v in_="${i_n}" 'BEGIN {
  if (t == "nan" || i == "nan") { print "FAIL: no ATE"; exit 1 }
  if (in_ < 0.8 * tn) { printf "FAIL: images published %d poses, tracks %d\n", in_, tn; exit 1 }
  if (i > 2 * t) { printf "FAIL: images ATE %.3f m > 2x tracks %.3f m\n", i, t; exit 1 }
  printf "PASS: images/tracks ATE ratio %.2f (limit 2)\n", i / t }'
