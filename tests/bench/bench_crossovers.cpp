// Crossovers and adjustment of a campaign (issue 14): 20 flights × 30 lines
// must take under 1 s. Flights 1–10 fly 30 east–west lines each (300 lines,
// 2.4 km apart, 100 km long), flights 11–20 fly 30 north–south ties each
// (300 ties, 3.3 km apart, 110 km): 90 000 crossovers, 600 lines, 600 000
// samples at 1 Hz (≈ 100 m apart).
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "engine/campaign/crossover_adjustment.hpp"
#include "engine/campaign/crossovers.hpp"

using namespace strapgrav;

namespace {

std::vector<SurveyLine> campaign_20x30() {
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<SurveyLine> lines;
  auto field = [](double lat, double lon) { return 20.0 * std::sin(lat * 40.0) + 15.0 * std::cos(lon * 25.0); };
  double t = 0.0;
  for (int f = 0; f < 20; ++f) {
    const bool ties = f >= 10;
    for (int k = 0; k < 30; ++k) {
      const int i = (f % 10) * 30 + k;  // the line's place in the grid
      // (names built with append: GCC 12 warns falsely on "F" + std::to_string at -O2.)
      SurveyLine l{std::string("F").append(std::to_string(f + 1)),
                   std::string(ties ? "T" : "L").append(std::to_string(100 + k)), {}};
      const double bias = 2.0 * n01(rng);
      const int n = 1000;
      for (int s = 0; s < n; ++s) {
        const double lat = ties ? 49.95 + s * 0.001 : 50.0 + i * 0.0033;
        const double lon = ties ? 10.0 + i * 0.0047 : 10.0 + s * 0.0014;
        l.points.push_back({t + s, lat, lon, 3000.0, field(lat, lon) + bias + 0.3 * n01(rng), 0.4});
      }
      t += n + 200.0;
      lines.push_back(std::move(l));
    }
  }
  return lines;
}

}  // namespace

static void BM_CrossoversAndAdjustment20x30(benchmark::State& state) {
  const std::vector<SurveyLine> lines = campaign_20x30();
  std::size_t n = 0;
  for (auto _ : state) {
    const std::vector<Crossover> xs = find_crossovers(lines);
    const AdjustmentResult r = adjust_crossovers(lines, xs);
    n = xs.size();
    benchmark::DoNotOptimize(r.rms_after_mgal);
  }
  state.counters["crossovers"] = static_cast<double>(n);
  state.counters["lines"] = static_cast<double>(lines.size());
}
BENCHMARK(BM_CrossoversAndAdjustment20x30)->Unit(benchmark::kMillisecond)->MinTime(2.0);

static void BM_Crossovers20x30(benchmark::State& state) {
  const std::vector<SurveyLine> lines = campaign_20x30();
  for (auto _ : state) benchmark::DoNotOptimize(find_crossovers(lines).size());
}
BENCHMARK(BM_Crossovers20x30)->Unit(benchmark::kMillisecond);
