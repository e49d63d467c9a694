#!/usr/bin/env bash
# Sanitizer and fuzzing runs (issue 13, "Prove it"), bounded for CI; run by
# deploy/test.sh after the test suite (build/ must be built: the TSan build
# links its engine libraries). Each step prints its wall time.
#
#  1. build-asan (clang-14, -fsanitize=address,undefined, libFuzzer coverage
#     on every library): the fuzz targets of tests/fuzz, the formats and
#     estimation unit tests and the HTTP/database integration tests.
#  2. Each fuzz target for FUZZ_SECONDS (6; STRAPGRAV_LONG=1: 300) over its
#     committed corpus, two at a time (2 cores): a crash, a sanitizer report,
#     an exception other than InputError, a broken property or an input
#     slower than 10 s fails the run; the reproducer is left in
#     build-asan/fuzz-artifacts/.
#  3. The unit and integration tests of step 1 under ASan+UBSan.
#  4. build-tsan (gcc, -fsanitize=thread on db/, api/, server/ and the
#     tests; the engine, which starts no thread, linked from build/): the
#     service tests that run the HTTP threads, the handler pool, uploads, the
#     worker pool and the lease keeper, under TSan. Asio's fenced blocks are
#     off there (BOOST_ASIO_DISABLE_FENCED_BLOCK): TSan does not model
#     std::atomic_thread_fence (gcc refuses it, -Wtsan); Asio's queues are
#     mutex-protected, which TSan sees.
# Any sanitizer report aborts the process (no recovery), so it fails its step.
set -euo pipefail
cd "$(dirname "$0")/.."
# Idempotent; also the dashboard's npm libraries (web/node_modules), which configuring needs.
bash deploy/install-deps.sh
root=$PWD
jobs=$(nproc)
fuzz_seconds=6
if [ "${STRAPGRAV_LONG:-0}" = 1 ]; then fuzz_seconds=300; fi

# The engine's fuzz targets (readers and parsers) run in every CI run; the
# service's (router, HTTP request parser) need the api, db and service
# libraries and Boost.Beast built under ASan too, which doubles the ASan
# build (11.4 min on 2 idle cores for everything against CI's 40-min budget
# for the whole suite): they, and the integration tests under ASan, run with
# STRAPGRAV_LONG=1 (or STRAPGRAV_SANITIZE_SERVICE=1).
FUZZERS=(fuzz_imu_csv fuzz_imr fuzz_sgb fuzz_gnss_csv fuzz_rtklib_pos fuzz_processing_config
         fuzz_scenario fuzz_calibration)
SERVICE_FUZZERS=(fuzz_router fuzz_http_request)
# The engine's readers and the filter's numerics (fast, no simulation of a
# whole flight: those are covered by the ordinary suite and take minutes
# under ASan).
# In the bounded CI form four of them (the fresh-clone run of the whole
# suite reached 41.5 min of CI's 40 with twelve and 15-s fuzzing); all
# twelve with STRAPGRAV_LONG=1 or STRAPGRAV_SANITIZE_SERVICE=1.
ASAN_UNIT=(test_field_formats test_gnss_columns test_gravity_csv test_json_text test_product_export
           test_series_check test_series_files test_series_io test_processing_config
           test_kalman_filter test_lowpass_variance test_rts_smoother)
ASAN_UNIT_BOUNDED=(test_field_formats test_gnss_columns test_series_io test_rts_smoother)  # test_kalman_filter: 67 s under ASan
# The service's request handling end to end (HTTP, uploads, validators, the
# database layer and the job queue).
ASAN_INTEGRATION=(test_http test_http_uploads test_http_hardening test_http_contract test_job_queue)
# Everything with threads: HTTP I/O and handler threads, upload streaming,
# the worker pool and its lease keeper, the queue under concurrent workers.
TSAN_TESTS=(test_http test_http_uploads test_job_queue test_workers)
if [ "${STRAPGRAV_LONG:-0}" = 1 ] || [ "${STRAPGRAV_SANITIZE_SERVICE:-0}" = 1 ]; then
  FUZZERS+=("${SERVICE_FUZZERS[@]}")
else
  echo "== sanitizers: bounded form: the engine's fuzz targets and unit tests under ASan+UBSan, the service tests"
  echo "   under TSan; the service's fuzz targets and its integration tests under ASan with STRAPGRAV_LONG=1"
  ASAN_INTEGRATION=()
  ASAN_UNIT=("${ASAN_UNIT_BOUNDED[@]}")
fi

step_start=0
step() { step_start=$(date +%s); echo "== sanitizers: $*"; }
done_step() { echo "== sanitizers: $1 took $(( $(date +%s) - step_start )) s"; }
total_start=$(date +%s)

export ASAN_OPTIONS=abort_on_error=1:detect_leaks=1:strict_string_checks=1:check_initialization_order=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1

step "build-asan (clang, address+undefined, fuzzers)"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -gline-tables-only" \
      -DCMAKE_CXX_COMPILER=clang++ -DSTRAPGRAV_SANITIZE=address,undefined -DSTRAPGRAV_FUZZ=ON >/dev/null
cmake --build build-asan -j"$jobs" --target "${FUZZERS[@]}" "${ASAN_UNIT[@]}" ${ASAN_INTEGRATION[@]+"${ASAN_INTEGRATION[@]}"} >/dev/null
done_step build-asan

step "fuzzing, ${fuzz_seconds} s per target"
rm -rf build-asan/fuzz-artifacts build-asan/fuzz-logs
mkdir -p build-asan/fuzz-artifacts build-asan/fuzz-logs
run_fuzzer() {  # run_fuzzer NAME: new inputs go to a scratch corpus, the committed one is only read
  local name=$1 scratch
  scratch=$(mktemp -d)
  # A smaller quarantine than ASan's 256 MB: the readers allocate blocks per input (2x the rate).
  if ASAN_OPTIONS=$ASAN_OPTIONS:quarantine_size_mb=16 build-asan/"$name" -max_total_time="$fuzz_seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix=build-asan/fuzz-artifacts/"$name"- "$scratch" tests/fuzz/corpus/"$name" \
       >build-asan/fuzz-logs/"$name".log 2>&1; then
    echo "$name: ok, $(grep -o 'stat::number_of_executed_units: *[0-9]*' build-asan/fuzz-logs/"$name".log |
                         grep -o '[0-9]*$') runs, $(ls "$scratch" | wc -l) new inputs"
  else
    echo "$name: FAILED (build-asan/fuzz-logs/$name.log):"
    grep -E -m5 "ERROR|fuzz property|threw|SUMMARY|Test unit written" build-asan/fuzz-logs/"$name".log || true
    rm -rf "$scratch"
    return 1
  fi
  rm -rf "$scratch"
}
export -f run_fuzzer
export fuzz_seconds
printf '%s\n' "${FUZZERS[@]}" | xargs -P "$jobs" -I{} bash -c 'run_fuzzer {}'
done_step fuzzing

step "unit and integration tests under ASan+UBSan"
for t in "${ASAN_UNIT[@]}"; do build-asan/"$t" --gtest_brief=1 >build-asan/"$t".log 2>&1 ||
  { cat build-asan/"$t".log; echo "== sanitizers: $t FAILED under ASan+UBSan"; exit 1; }; done
for t in ${ASAN_INTEGRATION[@]+"${ASAN_INTEGRATION[@]}"}; do build-asan/"$t" --gtest_brief=1 >build-asan/"$t".log 2>&1 ||
  { cat build-asan/"$t".log; echo "== sanitizers: $t FAILED under ASan+UBSan"; exit 1; }; done
done_step "ASan+UBSan tests (${#ASAN_UNIT[@]} unit, ${#ASAN_INTEGRATION[@]} integration)"

step "build-tsan (gcc, thread; engine from build/)"
cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1 -DNDEBUG -DBOOST_ASIO_DISABLE_FENCED_BLOCK" \
      -DSTRAPGRAV_SANITIZE=thread -DSTRAPGRAV_ENGINE_PREBUILT="$root/build" >/dev/null
cmake --build build-tsan -j"$jobs" --target "${TSAN_TESTS[@]}" sg_test_worker >/dev/null
done_step build-tsan

step "service tests under TSan"
for t in "${TSAN_TESTS[@]}"; do build-tsan/"$t" --gtest_brief=1 >build-tsan/"$t".log 2>&1 ||
  { cat build-tsan/"$t".log; echo "== sanitizers: $t FAILED under TSan"; exit 1; }; done
done_step "TSan tests (${TSAN_TESTS[*]})"

echo "== sanitizers: all steps passed in $(( $(date +%s) - total_start )) s"
