#!/usr/bin/env bash
# Whole-process time of `skygvins spp` against RTKLIB `rnx2rtkp` with the same settings
# (single point, L1, 10 deg mask, broadcast Klobuchar, Saastamoinen, same systems) on the same files.
# Prints the median time of each and the ratio ours / rnx2rtkp (must be <= 1.0).
#   bench/spp/run_bench.sh --skygvins build/tools/skygvins/skygvins [--short] [--data ../shared/data/gnss_rinex]
# --short: one small case and few runs (ctest smoke run: checks that the bench works, not the ratio).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
skygvins="" short=0 data="$here/../../../shared/data/gnss_rinex"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --skygvins) skygvins="$2"; shift 2 ;;
    --short) short=1; shift ;;
    --data) data="$2"; shift 2 ;;
    *) echo "run_bench.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ -x "$skygvins" ]] || { echo "run_bench.sh: --skygvins must point to the built skygvins binary" >&2; exit 2; }
command -v rnx2rtkp >/dev/null || { echo "run_bench.sh: rnx2rtkp (Debian package rtklib) not installed" >&2; exit 2; }
[[ -d "$data" ]] || { echo "run_bench.sh: data folder $data missing" >&2; exit 2; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# case name | obs | nav | our --systems | RTKLIB pos1-navsys bit mask (G1 R4 E8 C32)
cases=("esbc_grec|ESBC00DNK_R_20201770000_01H_30S_MO.rnx|ESBC00DNK_R_20201770000_01D_MN.rnx|GREC|45"
       "geonet_0759|07590920.05o|07590920.05n|G|1"
       "geonet_3040|30400920.05o|30400920.05n|G|1")
runs=15
if [[ $short == 1 ]]; then cases=("${cases[1]}"); runs=3; fi

median() { python3 -c 'import sys,statistics; print(statistics.median(float(x) for x in sys.argv[1:]))' "$@"; }
time_loop() {  # prints one wall time (s) per run of the command in "$@"
  for ((i = 0; i < runs; i++)); do
    local t0 t1
    t0=$(date +%s%N); "$@" >/dev/null 2>&1; t1=$(date +%s%N)
    python3 -c "print(($t1 - $t0) / 1e9)"
  done
}

total_ours=0 total_rtk=0
printf '%-12s %12s %12s %8s\n' case ours_s rnx2rtkp_s ratio
ratios=()
for c in "${cases[@]}"; do
  IFS='|' read -r name obs nav sys navsys <<<"$c"
  conf="$tmp/$name.conf"
  printf 'pos1-posmode=single\npos1-elmask=10\npos1-ionoopt=brdc\npos1-tropopt=saas\npos1-navsys=%s\nout-solformat=xyz\n' "$navsys" >"$conf"
  ours=("$skygvins" spp --obs "$data/$obs" --nav "$data/$nav" --systems "$sys" --elevation-mask 10 --out "$tmp/$name.csv")
  rtk=(rnx2rtkp -k "$conf" -o "$tmp/$name.pos" "$data/$obs" "$data/$nav")
  "${ours[@]}" 2>/dev/null || { echo "run_bench.sh: skygvins spp failed on $name" >&2; exit 1; }
  "${rtk[@]}" 2>/dev/null || { echo "run_bench.sh: rnx2rtkp failed on $name" >&2; exit 1; }
  if command -v hyperfine >/dev/null; then
    hyperfine -N --warmup 1 --runs "$runs" --export-json "$tmp/$name.json" "${ours[*]}" "${rtk[*]}" >/dev/null 2>&1 ||
      hyperfine --warmup 1 --runs "$runs" --export-json "$tmp/$name.json" "${ours[*]}" "${rtk[*]}" >/dev/null
    read -r mo mr < <(python3 -c 'import json,sys; r=json.load(open(sys.argv[1]))["results"]; print(r[0]["median"], r[1]["median"])' "$tmp/$name.json")
  else
    mo=$(median $(time_loop "${ours[@]}"))
    mr=$(median $(time_loop "${rtk[@]}"))
  fi
  ratio=$(python3 -c "print('%.3f' % ($mo / $mr))")
  ratios+=("$ratio")
  printf '%-12s %12.4f %12.4f %8s\n' "$name" "$mo" "$mr" "$ratio"
done
worst=$(python3 -c 'import sys; print(max(float(x) for x in sys.argv[1:]))' "${ratios[@]}")
echo "median whole-process time ratio ours/rnx2rtkp: worst case $worst (must be <= 1.0)"
if [[ $short == 0 ]] && python3 -c "import sys; sys.exit(0 if $worst <= 1.0 else 1)"; then exit 0; fi
[[ $short == 1 ]] && exit 0
exit 1
