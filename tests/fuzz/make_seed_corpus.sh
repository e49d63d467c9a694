#!/usr/bin/env bash
# Writes the seed corpora of the fuzz targets (tests/fuzz/corpus/<target>/)
# with strapgrav's own writers: write_seed_corpus (formats, configs,
# scenarios) and, for calibration documents, `strapgrav simulate-lab` +
# `strapgrav calibrate` on small lab sessions (compacted JSON). The corpora
# are committed; run this only to renew them. Findings' reproducers
# (corpus/<target>/regress-*) are kept.
#   usage: tests/fuzz/make_seed_corpus.sh BUILD_DIR_WITH_write_seed_corpus STRAPGRAV_EXE
set -euo pipefail
build=$(realpath "$1")
exe=$(realpath "$2")
cd "$(dirname "$0")"
cmake --build "$build" --target write_seed_corpus >/dev/null
find corpus -type f ! -name 'regress-*' -delete 2>/dev/null || true
"$build/write_seed_corpus" corpus
cp ../data/short_survey.json corpus/fuzz_scenario/short_survey
cp ../data/lab_bsc_26.json corpus/fuzz_scenario/lab_bsc_26

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
lab() {  # lab NAME TEMPERATURES POSES
  cat >"$work/$1.json" <<JSON
{"name":"$1","serial":"SIM-0001","seed":1,"rate_hz":10,
 "site":{"lat_deg":52.3867,"lon_deg":9.7125,"h_m":60.0},
 "table":{"azimuth_deg":0.0,"max_rate_deg_per_s":20.0,"min_move_s":2.0},
 "oven":{"temperatures_c":$2,"initial_c":10.0,"settle_s":600.0,"sensor_lag_s":120.0},
 "poses":$3}
JSON
  "$exe" simulate-lab --scenario "$work/$1.json" --out "$work/$1" --quiet
}
lab bsc '[20.0]' '{"sets":["26"],"hold_s":40.0,"repetitions":1}'
lab thermal '[10.0,25.0,40.0]' '{"sets":["26"],"hold_s":40.0,"repetitions":1}'
lab lut '[10.0,25.0,40.0]' '{"sets":["level","grid"],"hold_s":10.0,"repetitions":1,
  "grid_roll_deg":{"from":-10,"to":10,"step":10},"grid_pitch_deg":{"from":-6,"to":6,"step":6}}'
cal() {  # cal NAME SESSION calibrate-options...
  local name=$1 session=$2
  shift 2
  "$exe" calibrate --input "$work/$session" --out "$work/$name.json" "$@" >/dev/null
  python3 -c 'import json,sys; print(json.dumps(json.load(open(sys.argv[1])), separators=(",", ":")))' \
    "$work/$name.json" >"corpus/fuzz_calibration/$name"
}
mkdir -p corpus/fuzz_calibration
cal bsc bsc --method bsc
cal bssc bsc --method bssc
cal thermal_bssc thermal --method thermal
cal thermal_zbias thermal --method thermal --model zbias
cal lut lut --method lut
du -sh corpus
