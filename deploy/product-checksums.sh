#!/usr/bin/env bash
# SHA-256 of everything `strapgrav` writes for the test flights and the bench
# flight: the simulations (imu, gnss, truth), the lab session and its BSC, and
# the products of `process` (gravity.csv, closure.json, lines.json, the
# report and product.json without their run-time fields) without and with a calibration.
#
#   bash deploy/product-checksums.sh [EXE] > sums.txt
#   diff sums-before.txt sums-after.txt     # a refactoring changes nothing
#
# STRAPGRAV_QUICK=1 leaves out the 6-hour bench flight; STRAPGRAV_KEEP=DIR
# writes everything into DIR (kept) instead of a temporary directory.
set -euo pipefail
cd "$(dirname "$0")/.."
exe=$(realpath "${1:-build/strapgrav}")
data=$(realpath tests/data)
if [ -n "${STRAPGRAV_KEEP:-}" ]; then
  mkdir -p "$STRAPGRAV_KEEP"
  work=$(realpath "$STRAPGRAV_KEEP")
else
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
fi
cd "$work"

sum() { (cd "$1" && for f in "${@:2}"; do [ -f "$f" ] && sha256sum "$f"; done) | sed "s#  #  $1/#"; }
# A JSON document without the fields that name this run (paths, times, the
# software version and the inputs' digests: provenance, not results).
json_sum() {
  [ -f "$1" ] || return 0  # a file an older strapgrav does not write
  python3 -c 'import json,sys,hashlib
d=json.load(open(sys.argv[1]))
def strip(o):
    if isinstance(o,dict): return {k:strip(v) for k,v in o.items() if k not in ("elapsed_s","file","files","inputs","path","version","started","finished","created_utc","times_s","software")}
    if isinstance(o,list): return [strip(v) for v in o]
    return o
print(hashlib.sha256(json.dumps(strip(d),sort_keys=True).encode()).hexdigest()+"  "+sys.argv[2])' "$1" "$2"
}

"$exe" simulate-lab --scenario "$data/lab_bsc_26.json" --out lab --quiet
sum lab imu.csv poses.csv lab.json
"$exe" calibrate --method bsc --input lab --out bsc.json >/dev/null
json_sum bsc.json "bsc.json(stripped)"

flights=(short_survey)
[ "${STRAPGRAV_QUICK:-0}" = 1 ] || flights+=(survey_6h)
for f in "${flights[@]}"; do
  "$exe" simulate --scenario "$data/$f.json" --out "$f" --quiet
  sum "$f" imu.csv gnss.csv truth.csv config.json
  for cal in none bsc; do
    args=()
    [ "$cal" = none ] || args=(--calibration bsc.json)
    out="$f/product-$cal"
    "$exe" process --imu "$f/imu.csv" --gnss "$f/gnss.csv" --config "$f/config.json" \
      "${args[@]}" --out "$out" --quiet
    sum "$out" gravity.csv closure.json lines.json
    json_sum "$out/report.json" "$out/report.json(stripped)"
    json_sum "$out/product.json" "$out/product.json(stripped)"
  done
done
