#!/usr/bin/env bash
# Benchmarks (never run as timed unit tests): Google Benchmark of the engine,
# then the CLI on a 6-hour 300 Hz flight.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/build.sh
./build/engine_bench --benchmark_min_time=1
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "== simulate and write a 6-hour 300 Hz flight (tests/data/survey_6h.json)"
/usr/bin/time -v ./build/strapgrav simulate --scenario tests/data/survey_6h.json --out "$out/six" --quiet \
  2> "$out/time.txt"
grep -E "Elapsed|Maximum resident" "$out/time.txt"
