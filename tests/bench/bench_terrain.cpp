// The RTM effect along a 6-hour flight (issue 17): 21 600 points at 1 Hz
// (100 m/s, 36 east–west lines of 60 km, 1.8 km apart, at 4 km), 100 km
// radius, 15″ DEM (3° × 3.6°, 720 × 864 cells, peaks of 2–3 km), under 30 s on
// one core; the second flight of the same area (the same lines flown again,
// 60 m to the north and 20 m higher, as a repeat flight keeps to its plan)
// through the first's lattice cache at least 5× faster.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "engine/terrain/rtm_lattice.hpp"
#include "tests/unit/terrain/terrain_fixture.hpp"

using namespace strapgrav;

namespace {

struct TrackPoint {
  double lat_deg, lon_deg, h_m;
};

std::vector<TrackPoint> six_hour_flight(double north_shift_m, double dh_m) {
  std::vector<TrackPoint> pts;
  const double m_per_deg_lat = 111200.0, m_per_deg_lon = 111200.0 * std::cos(46.5 * M_PI / 180.0);
  for (int line = 0; line < 36; ++line)
    for (int s = 0; s < 600; ++s) {
      const double east_m = (line % 2 == 0 ? s : 599 - s) * 100.0;
      pts.push_back({46.2 + (line * 1800.0 + north_shift_m) / m_per_deg_lat, 10.1 + east_m / m_per_deg_lon,
                     4000.0 + dh_m + 30.0 * std::sin(0.01 * s)});
    }
  return pts;
}

const RtmModel& model() {
  static const RtmModel m(test::make_grid(45.0, 8.7, 15.0, 720, 864, test::rough_height_m), RtmSettings{});
  return m;
}

void BM_RtmModelBuild(benchmark::State& state) {
  const DemGrid dem = test::make_grid(45.0, 8.7, 15.0, 720, 864, test::rough_height_m);
  for (auto _ : state) {
    RtmModel m(dem, RtmSettings{});
    benchmark::DoNotOptimize(&m);
  }
}

void BM_RtmFirstFlight(benchmark::State& state) {
  const auto pts = six_hour_flight(0.0, 0.0);
  const RtmModel& m = model();
  for (auto _ : state) {
    RtmLatticeCache cache(m, default_lattice_spacing(m));
    double sum = 0.0;
    for (const auto& p : pts) sum += cache.effect_mgal(p.lat_deg, p.lon_deg, p.h_m).z();
    benchmark::DoNotOptimize(sum);
    state.counters["nodes"] = static_cast<double>(cache.nodes());
  }
}

void BM_RtmSecondFlight(benchmark::State& state) {
  const auto first = six_hour_flight(0.0, 0.0), second = six_hour_flight(60.0, 20.0);
  const RtmModel& m = model();
  RtmLatticeCache cache(m, default_lattice_spacing(m));
  for (const auto& p : first) (void)cache.effect_mgal(p.lat_deg, p.lon_deg, p.h_m);
  for (auto _ : state) {
    double sum = 0.0;
    for (const auto& p : second) sum += cache.effect_mgal(p.lat_deg, p.lon_deg, p.h_m).z();
    benchmark::DoNotOptimize(sum);
  }
  state.counters["nodes"] = static_cast<double>(cache.nodes());
}

void BM_RtmDirectFlight(benchmark::State& state) {
  const auto pts = six_hour_flight(0.0, 0.0);
  const RtmModel& m = model();
  for (auto _ : state) {
    double sum = 0.0;
    for (const auto& p : pts) sum += m.effect_mgal(p.lat_deg, p.lon_deg, p.h_m).z();
    benchmark::DoNotOptimize(sum);
  }
}

}  // namespace

BENCHMARK(BM_RtmModelBuild)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_RtmFirstFlight)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_RtmSecondFlight)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_RtmDirectFlight)->Unit(benchmark::kSecond)->Iterations(1);
