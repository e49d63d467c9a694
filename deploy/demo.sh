#!/usr/bin/env bash
# The main job end to end: installs the dependencies (idempotently, through
# deploy/install-deps.sh), builds strapgrav into build/ and runs
# `strapgrav demo`: the service with its embedded PostgreSQL, a simulated
# campaign of three survey flights uploaded and processed through the HTTP
# API, the closure table, the accuracy against the simulated truth, and
# where to look (URLs, tokens, data directory). Arguments are passed on,
# e.g. `bash deploy/demo.sh --data DIR --serve` (see `strapgrav demo --help`).
# The engine alone, without the service: deploy/demo-engine.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target strapgrav
exec ./build/strapgrav demo "$@"
