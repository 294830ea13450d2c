#!/usr/bin/env bash
# End-to-end checks of `skygvins spp`: CSV columns and rows, summary, and exit codes with clear
# messages on bad input. Usage: cli_spp_test.sh SKYGVINS_BINARY SOURCE_DIR DATA_DIR
set -uo pipefail
bin="$1" src="$2" data="$3"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail=0
check() {  # name expected_rc regex_in_stderr cmd...
  local name="$1" want="$2" re="$3"
  shift 3
  "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  if [[ $rc != "$want" ]]; then echo "FAIL $name: exit $rc, expected $want"; cat "$tmp/err"; fail=1; return; fi
  if ! grep -Eq -- "$re" "$tmp/err"; then echo "FAIL $name: stderr lacks /$re/"; cat "$tmp/err"; fail=1; return; fi
  echo "ok   $name"
}
corpus="$src/tests/fuzz/corpus"
check missing_args 2 "--obs and at least one --nav are required" "$bin" spp
check unknown_option 2 "unknown option '--bogus'" "$bin" spp --bogus
check bad_system 2 "unknown system 'X'" "$bin" spp --obs a --nav b --systems GX
check bad_mask 2 "elevation_mask_deg" "$bin" spp --obs a --nav b --elevation-mask 91
check missing_obs 1 "cannot open observation file '/nonexistent.obs'" "$bin" spp --obs /nonexistent.obs --nav "$corpus/fuzz_rinex_nav/v3_mixed.rnx"
check corrupted_obs 1 "v3_bad_value.rnx:[0-9]+: field 'G05 C1C': not a number" \
  "$bin" spp --obs "$corpus/fuzz_rinex_obs/v3_bad_value.rnx" --nav "$corpus/fuzz_rinex_nav/v3_mixed.rnx"
check truncated_nav 1 "v3_truncated.rnx:[0-9]+: field 'record': truncated" \
  "$bin" spp --obs "$corpus/fuzz_rinex_obs/v3_valid.rnx" --nav "$corpus/fuzz_rinex_nav/v3_truncated.rnx"
if [[ -f "$data/07590920.05o" ]]; then
  check geonet_run 0 "3D RMS" "$bin" spp --obs "$data/07590920.05o" --nav "$data/07590920.05n" --out "$tmp/sol.csv"
  head -1 "$tmp/sol.csv" | grep -q "^gps_week,gps_tow_s,status,ecef_x_m,ecef_y_m,ecef_z_m,lat_deg,lon_deg,height_m,.*num_sats,gdop,residual_rms_m,.*excluded$" ||
    { echo "FAIL csv_header: $(head -1 "$tmp/sol.csv")"; fail=1; }
  rows=$(($(wc -l <"$tmp/sol.csv") - 1))
  [[ $rows == 120 ]] || { echo "FAIL csv_rows: $rows rows, expected 120"; fail=1; }
  grep -q "LOW_ELEVATION" "$tmp/sol.csv" || { echo "FAIL csv_reasons: no excluded satellite listed"; fail=1; }
  # stdout when no --out
  "$bin" spp --obs "$data/07590920.05o" --nav "$data/07590920.05n" >"$tmp/stdout.csv" 2>/dev/null
  sed -n 2p "$tmp/stdout.csv" | grep -q "^1316,518400.000,OK," || { echo "FAIL stdout_csv: $(sed -n 2p "$tmp/stdout.csv")"; fail=1; }
else
  echo "skip geonet_run: $data missing"
fi
exit $fail
