#!/usr/bin/env bash
# The whole test suite: installs, builds, runs every test through CTest.
# Long runs (big simulations, soak) carry the CTest label "long" and run in
# their bounded form unless STRAPGRAV_LONG=1. Then the sanitizer and fuzzing
# runs (deploy/test-sanitizers.sh: ASan+UBSan with libFuzzer, TSan; bounded,
# STRAPGRAV_LONG=1 fuzzes longer).
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/build.sh
ctest --test-dir build --output-on-failure -j2 --timeout 1500
bash deploy/test-sanitizers.sh
