// Mechanization epochs per second on one core (issue 2 target ≥ 5 M/s), and
// simulate-and-write time of a long flight (see deploy/bench.sh for the
// 6-hour run through the CLI).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "engine/earth/earth.hpp"
#include "engine/nav/mechanization.hpp"

using namespace strapgrav;

static void BM_Mechanization300Hz(benchmark::State& state) {
  // A level flight at 90 m/s with a gentle coning motion, 300 Hz.
  const double dt = 1.0 / 300.0;
  std::vector<ImuSample> imu(3000);
  for (std::size_t k = 0; k < imu.size(); ++k) {
    const double t = static_cast<double>(k + 1) * dt;
    imu[k].time_s = t;
    imu[k].dv_mps = Eigen::Vector3d(1e-4 * std::sin(t), 2e-4 * std::cos(t), -9.81 * dt);
    imu[k].dtheta_rad = Eigen::Vector3d(1e-4 * std::sin(2 * t), 1e-4 * std::cos(2 * t), 3e-6);
  }
  NavState s0;
  s0.lat_rad = 0.87;
  s0.lon_rad = 0.17;
  s0.h_m = 3000;
  s0.vel_ned_mps = Eigen::Vector3d(90, 0, 0);
  const NormalGravityModel g;
  long epochs = 0;
  for (auto _ : state) {
    Strapdown nav(s0, g);
    for (const ImuSample& s : imu) benchmark::DoNotOptimize(nav.update(s));
    epochs += static_cast<long>(imu.size());
    // Keep the time stamps increasing for the next pass.
  }
  state.counters["epochs_per_s"] = benchmark::Counter(static_cast<double>(epochs), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Mechanization300Hz);

static void BM_NormalGravity(benchmark::State& state) {
  double lat = 0.87;
  for (auto _ : state) {
    benchmark::DoNotOptimize(earth::normal_gravity_ned(lat, 3000.0));
    lat += 1e-9;
  }
}
BENCHMARK(BM_NormalGravity);

BENCHMARK_MAIN();
