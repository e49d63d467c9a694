// Reading the field formats (issue 12): imu.csv must parse at ≥ 300 MB/s and
// SGB at ≥ 1 GB/s on one core. The files (a 30-min 300 Hz IMU record written
// by strapgrav's own writers, 540 000 samples with temperature) are made
// once in the temporary directory and read from the page cache, so the
// figures are the parser's, not the disk's.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <random>
#include <unistd.h>

#include "engine/formats/series_files.hpp"

using namespace strapgrav;
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kSamples = 540'000;

/// Samples like a navigation-grade IMU's at 300 Hz in level flight: noisy
/// increments at full precision (no short decimal strings that would flatter the parser).
std::vector<ImuSample> flight_samples() {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<ImuSample> s(kSamples);
  for (std::size_t k = 0; k < kSamples; ++k) {
    s[k].time_s = 345600.0 + static_cast<double>(k + 1) / 300.0;
    s[k].dv_mps = {1e-4 * n(rng), 1e-4 * n(rng), -9.81 / 300.0 + 1e-4 * n(rng)};
    s[k].dtheta_rad = {1e-6 * n(rng), 1e-6 * n(rng), 1e-6 * n(rng)};
    s[k].temp_c = 35.0 + 0.01 * n(rng);
  }
  return s;
}

/// The benchmark file of a format, written on first use.
const std::string& file_of(ImuFormat f) {
  static std::vector<ImuSample> samples = flight_samples();
  static std::map<ImuFormat, std::string> paths;
  auto it = paths.find(f);
  if (it == paths.end()) {
    const fs::path p = fs::temp_directory_path() / ("strapgrav-bench-" + std::to_string(::getpid()) + "." + to_string(f));
    write_imu_file(p.string(), f, samples);
    it = paths.emplace(f, p.string()).first;
  }
  return it->second;
}

void read_format(benchmark::State& state, ImuFormat f) {
  const std::string& path = file_of(f);
  const auto bytes = static_cast<std::int64_t>(fs::file_size(path));
  (void)read_imu_file(path);  // into the page cache
  for (auto _ : state) {
    auto s = read_imu_file(path);
    benchmark::DoNotOptimize(s.data());
  }
  state.SetBytesProcessed(state.iterations() * bytes);
  state.counters["samples_per_s"] =
      benchmark::Counter(static_cast<double>(kSamples) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_ReadImuCsv(benchmark::State& state) { read_format(state, ImuFormat::kCsv); }
void BM_ReadImuSgb(benchmark::State& state) { read_format(state, ImuFormat::kSgb); }
void BM_ReadImuImr(benchmark::State& state) { read_format(state, ImuFormat::kImr); }

}  // namespace

BENCHMARK(BM_ReadImuCsv)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ReadImuSgb)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ReadImuImr)->Unit(benchmark::kMillisecond)->MinTime(2.0);
