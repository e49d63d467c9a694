#!/usr/bin/env bash
# The engine alone, without the service: installs, builds, simulates a short
# survey flight (error-free sensors) and checks the strapdown mechanization
# against the truth, then processes a navigation-grade flight and evaluates
# the product. (The main job, with the service, is deploy/demo.sh.)
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/build.sh
out=${STRAPGRAV_DEMO_OUT:-out/demo}
mkdir -p "$out"
echo "== simulate: tests/data/short_survey.json (error-free) -> $out/ideal"
./build/strapgrav simulate --scenario tests/data/short_survey.json --ideal --out "$out/ideal"
echo "== navigation check: 600 s free-inertial from the true state after take-off"
./build/strapgrav navcheck --dir "$out/ideal" --duration-s 600
echo "== simulate: the same flight with a navigation-grade IMU and PPK GNSS -> $out/navgrade"
./build/strapgrav simulate --scenario tests/data/short_survey.json --out "$out/navgrade"
echo "== process the navigation-grade flight -> $out/navgrade/product"
./build/strapgrav process --imu "$out/navgrade/imu.csv" --gnss "$out/navgrade/gnss.csv" \
  --config "$out/navgrade/config.json" --out "$out/navgrade/product"
echo "== accuracy of the product against the simulated truth"
./build/strapgrav evaluate --product "$out/navgrade/product/gravity.csv" --truth "$out/navgrade/truth.csv"
echo "Results: $out/ideal and $out/navgrade (imu.csv gnss.csv truth.csv scenario.json config.json, product/)"
