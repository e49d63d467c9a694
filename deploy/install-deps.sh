#!/usr/bin/env bash
# Installs every Debian 12 package strapgrav needs to build, test and run.
# Idempotent: packages already present are left alone; apt is only called
# when something is missing.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev            # linear algebra (fixed-size filter matrices)
  libgeographiclib-dev     # WGS84 normal gravity, geodesy
  libboost1.81-dev         # Boost.Beast / Asio (header-only)
  nlohmann-json3-dev       # JSON documents and HTTP bodies
  libcli11-dev             # command line
  libpq-dev                # PostgreSQL client library
  libssl-dev               # SHA-256 of uploads (libcrypto)
  postgresql               # embedded / test database server (initdb, postgres)
  libgtest-dev libgmock-dev googletest
  libbenchmark-dev
  libgeotiff-dev           # GeoTIFF DEMs of the RTM reduction (libgdal-dev cannot be installed beside libboost1.81-dev)
  gmt                      # GMT x2sys: the reference crossover implementation the tests compare with
  python3-jsonschema       # the tests validate the GeoJSON export against an RFC 7946 schema (another JSON library than the writer's)
  clang libclang-rt-14-dev # the ASan+UBSan build and the libFuzzer targets (deploy/test-sanitizers.sh)
  chromium                 # headless browser of the dashboard and report.html tests (test_dashboard, test_report_html)
)
# The dashboard's npm libraries (web/package.json) need node and npm; a
# machine that has them from elsewhere (NodeSource) keeps its own.
if ! command -v npm >/dev/null 2>&1; then
  PACKAGES+=(npm)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "install-deps: missing packages: ${missing[*]} (run as root)" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The dashboard's libraries (uPlot), embedded into the binary at build time:
# `npm ci` from the committed package-lock.json into web/node_modules, only
# when the lock file changed since the last install (npm records it in
# node_modules/.package-lock.json), so that the build then works offline.
web="$(cd "$(dirname "$0")/.." && pwd)/web"
if [ ! -f "$web/node_modules/.package-lock.json" ] || [ "$web/package-lock.json" -nt "$web/node_modules/.package-lock.json" ]; then
  (cd "$web" && npm ci --no-audit --no-fund --loglevel=error)
fi
