#!/usr/bin/env bash
# Benchmarks (never run as timed unit tests): Google Benchmark of the engine,
# then the CLI on a 6-hour 300 Hz flight.
# `bash deploy/bench.sh service`: the service benchmarks only — upload
# throughput on loopback into a durable embedded PostgreSQL (target
# >= 100 MB/s; STRAPGRAV_BENCH_MIB sets the file size, default 256) and
# GET /v1/jobs/{id} latency with 100 concurrent pollers while two jobs run
# (target p99 < 20 ms); the figures are the "[ measure ]" lines.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = service ]; then
  bash deploy/install-deps.sh
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build -j"$(nproc)" --target test_http_bench
  STRAPGRAV_BENCH_MIB=${STRAPGRAV_BENCH_MIB:-256} exec ./build/test_http_bench
fi
bash deploy/build.sh
./build/engine_bench --benchmark_min_time=1
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "== simulate and write a 6-hour 300 Hz flight (tests/data/survey_6h.json)"
/usr/bin/time -v ./build/strapgrav simulate --scenario tests/data/survey_6h.json --out "$out/six" --quiet \
  2> "$out/time.txt"
grep -E "Elapsed|Maximum resident" "$out/time.txt"
echo "== process it end to end (read, filter, smoother, product) on one core"
/usr/bin/time -v ./build/strapgrav process --imu "$out/six/imu.csv" --gnss "$out/six/gnss.csv" \
  --config "$out/six/config.json" --out "$out/six/product" --quiet 2> "$out/time.txt"
grep -E "User time|System time|Elapsed|Maximum resident" "$out/time.txt"
echo "== the same flight from SGB (strapgrav convert): the binary format's end to end (target <= 6 s)"
./build/strapgrav convert --in "$out/six/imu.csv" --out "$out/six/imu.sgb"
/usr/bin/time -v ./build/strapgrav process --imu "$out/six/imu.sgb" --gnss "$out/six/gnss.csv" \
  --config "$out/six/config.json" --out "$out/six/product-sgb" --quiet 2> "$out/time.txt"
grep -E "User time|System time|Elapsed|Maximum resident" "$out/time.txt"
cmp "$out/six/product/gravity.csv" "$out/six/product-sgb/gravity.csv" && echo "same product from csv and sgb"
echo "== a 1-hour 200 Hz flight (tests/data/survey_200hz.json) from imu.csv (target <= 0.7 s)"
./build/strapgrav simulate --scenario tests/data/survey_200hz.json --out "$out/short" --quiet
/usr/bin/time -v ./build/strapgrav process --imu "$out/short/imu.csv" --gnss "$out/short/gnss.csv" \
  --config "$out/short/config.json" --out "$out/short/product" --quiet 2> "$out/time.txt"
grep -E "User time|System time|Elapsed|Maximum resident" "$out/time.txt"
echo "== a 10-hour 300 Hz flight (tests/data/survey_10h.json): peak memory of process (target < 2 GB)"
./build/strapgrav simulate --scenario tests/data/survey_10h.json --out "$out/ten" --quiet
/usr/bin/time -v ./build/strapgrav process --imu "$out/ten/imu.csv" --gnss "$out/ten/gnss.csv" \
  --config "$out/ten/config.json" --out "$out/ten/product" --quiet 2> "$out/time.txt"
grep -E "User time|System time|Elapsed|Maximum resident" "$out/time.txt"
./build/strapgrav evaluate --product "$out/ten/product/gravity.csv" --truth "$out/ten/truth.csv"
