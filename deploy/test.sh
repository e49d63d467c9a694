#!/usr/bin/env bash
# The whole test suite: installs, builds, runs every test through CTest.
# Long runs (big simulations, soak) carry the CTest label "long" and run in
# their bounded form unless STRAPGRAV_LONG=1.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/build.sh
ctest --test-dir build --output-on-failure -j2 --timeout 1500
