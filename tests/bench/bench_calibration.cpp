// Calibration benchmarks (issue 5):
//  - the lab simulator's throughput (a 64-hour session at 100 Hz is
//    23 M samples: counter sim_64h_100hz_s extrapolates from the measured rate);
//  - static-interval averaging of raw samples (samples/s);
//  - building a TRP look-up table from a 64-hour session of 15 temperatures ×
//    118 poses: the per-pose averages are SYNTHESISED (true specific force +
//    the noise-free sensor error + white noise of a 60-s average), so that the
//    benchmark times the table construction itself (deflection adjustment,
//    regrid, smoothing); reading and averaging the raw samples adds
//    23 M / (static-averaging rate) for 100 Hz data;
//  - the per-sample cost of applying a TRP table, a thermal BSSC model and a
//    BSC model (target: < 5 % of processing; the mechanization alone runs
//    at ~0.2 µs per epoch, bench_mechanization.cpp).
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "engine/calibration/calibration.hpp"
#include "engine/calibration/lut_build.hpp"
#include "engine/calibration/pose_average.hpp"
#include "engine/core/units.hpp"
#include "engine/earth/earth.hpp"
#include "engine/sensors/imu_error_generator.hpp"
#include "engine/simulation/lab_scenario.hpp"
#include "engine/simulation/lab_simulation.hpp"

using namespace strapgrav;

namespace {

constexpr double kSessionHours = 64.0;

/// The 64-hour TRP session of tests/data/lab_lut_64h.json.
LabScenario lut_session(double rate_hz) {
  LabScenario s;
  s.rate_hz = rate_hz;
  s.site.xi_arcsec = 3.0;
  s.site.eta_arcsec = -2.0;
  s.oven.temperatures_c = {-1.0, 2.8, 6.6, 10.4, 14.1, 17.9, 21.7, 25.5, 29.3, 33.1, 36.9, 40.6, 44.4, 48.2, 52.0};
  s.oven.settle_s = 7900.0;
  s.poses.sets = {"level", "grid"};
  for (int r = -45; r <= 45; r += 5) s.poses.grid_roll_deg.push_back(r);
  for (int p = -15; p <= 15; p += 6) s.poses.grid_pitch_deg.push_back(p);
  s.poses.hold_s = 60.0;
  s.imu = imu_profile("navigation-grade");
  const double q = kMicroG_mps2 / (kG0_mps2 * kG0_mps2);
  s.lab_errors.quadratic_per_mps2[2] = {0, 0, 40 * q, 0, 25 * q, -15 * q};
  return s;
}

struct NullSink final : LabSink {
  double acc = 0.0;
  void imu(const ImuSample& s) override { acc += s.dv_mps.z(); }
};

struct CollectSink final : LabSink {
  std::vector<ImuSample> v;
  void imu(const ImuSample& s) override { v.push_back(s); }
};

/// Synthesised per-pose averages of the 64-h session (see the file comment).
std::vector<PoseAverage> synthesised_averages() {
  const LabScenario s = lut_session(10.0);
  const LabSimulation sim(s);
  ImuErrorSpec spec = s.imu;
  spec.accel.white_noise.setZero();
  spec.accel.bias_instability.setZero();
  ImuErrorGenerator gen(spec, 1.0, 1);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double sigma = 4.0 * kMicroG_mps2 / std::sqrt(58.0);  // 4 µg/√Hz over a 58-s average
  std::vector<PoseAverage> out;
  for (const LabHold& h : sim.holds()) {
    if (h.pose.set == "settle") continue;
    PoseAverage p;
    p.hold = h;
    ImuSample truth;
    truth.dv_mps = h.f_true_mps2;
    truth.dtheta_rad = h.w_true_radps;
    const double temp = 0.5 * (h.sensor_start_c + h.sensor_end_c);
    const ImuSample m = gen.apply(truth, temp);
    p.avg.samples = 580;
    p.avg.t_start_s = h.t_start_s + 1.0;
    p.avg.t_end_s = h.t_end_s - 1.0;
    p.avg.f_mps2 = m.dv_mps + s.lab_errors.accel_error_mps2(h.f_true_mps2) + sigma * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    p.avg.omega_radps = m.dtheta_rad;
    p.avg.f_std_mps2.setConstant(sigma * std::sqrt(580.0));
    p.avg.temp_mean_c = p.avg.temp_min_c = p.avg.temp_max_c = temp;
    out.push_back(p);
  }
  return out;
}

LutOptions trp_options() {
  LutOptions o;
  const LabScenario s = lut_session(10.0);
  o.gravity_mps2 = s.gravity_mps2();
  o.latitude_rad = s.site.lat_deg * kDeg_rad;
  return o;
}

/// Samples as a flight would feed apply(): temperature, roll and pitch vary.
std::vector<ImuSample> flight_like_samples(std::size_t n) {
  std::vector<ImuSample> v(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * 0.005;
    v[k].time_s = t;
    v[k].dv_mps = Eigen::Vector3d(0.01 * std::sin(t), -0.02 * std::cos(t), -9.81) * 0.005;
    v[k].dtheta_rad = Eigen::Vector3d(1e-6, -2e-6, 3e-6);
    v[k].temp_c = 20.0 + 15.0 * std::sin(1e-3 * t);
  }
  return v;
}

}  // namespace

static void BM_LabSimulation100Hz(benchmark::State& state) {
  LabScenario s = lut_session(100.0);
  s.oven.temperatures_c = {20.0};
  s.oven.settle_s = 0.0;
  const LabSimulation sim(s);  // one temperature: 118 poses, ~2.1 h
  long samples = 0;
  for (auto _ : state) {
    NullSink sink;
    sim.run(sink);
    benchmark::DoNotOptimize(sink.acc);
    samples += sim.sample_count();
  }
  state.counters["samples_per_s"] = benchmark::Counter(static_cast<double>(samples), benchmark::Counter::kIsRate);
  state.counters["session_h"] = sim.duration_s() / 3600.0;
  state.counters["sim_64h_100hz_s"] = benchmark::Counter(
      static_cast<double>(samples) / (kSessionHours * 3600.0 * 100.0),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_LabSimulation100Hz)->Unit(benchmark::kMillisecond)->Iterations(2);

static void BM_StaticAveraging(benchmark::State& state) {
  LabScenario s = lut_session(100.0);
  s.oven.temperatures_c = {20.0};
  s.oven.settle_s = 0.0;
  s.poses.grid_pitch_deg = {-3.0, 3.0};
  const LabSimulation sim(s);
  CollectSink sink;
  sim.run(sink);
  long samples = 0;
  for (auto _ : state) {
    StaticIntervalDetector det;
    for (const ImuSample& x : sink.v) det.add(x);
    det.finish();
    benchmark::DoNotOptimize(det.intervals());
    samples += static_cast<long>(sink.v.size());
  }
  state.counters["samples_per_s"] = benchmark::Counter(static_cast<double>(samples), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_StaticAveraging)->Unit(benchmark::kMillisecond);

static void BM_BuildTrpLut64h(benchmark::State& state) {
  const std::vector<PoseAverage> poses = synthesised_averages();
  const LutOptions o = trp_options();
  std::size_t nodes = 0;
  for (auto _ : state) {
    const LookupTable t = build_lut(poses, o);
    nodes = t.accel.front().nodes();
    benchmark::DoNotOptimize(t.fit_rms_mps2);
  }
  state.counters["poses"] = static_cast<double>(poses.size());
  state.counters["nodes"] = static_cast<double>(nodes);
}
BENCHMARK(BM_BuildTrpLut64h)->Unit(benchmark::kMillisecond);

static void apply_benchmark(benchmark::State& state, const CalibrationDocument& d) {
  const std::vector<ImuSample> in = flight_like_samples(4096);
  std::vector<ImuSample> buf = in;
  long n = 0;
  for (auto _ : state) {
    for (std::size_t k = 0; k < buf.size(); ++k) {
      buf[k] = in[k];
      const double roll = 0.3 * std::sin(static_cast<double>(k) * 1e-3);
      benchmark::DoNotOptimize(apply(d, buf[k], roll, 0.05, 0.005));
    }
    n += static_cast<long>(buf.size());
  }
  state.counters["ns_per_sample"] =
      benchmark::Counter(static_cast<double>(n) * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

static void BM_ApplyTrpLut(benchmark::State& state) {
  CalibrationDocument d;
  d.method = CalibrationMethod::Lut;
  d.lut = build_lut(synthesised_averages(), trp_options());
  apply_benchmark(state, d);
}
BENCHMARK(BM_ApplyTrpLut);

// The table as processing applies it (`process --calibration`): the hook
// with the apparent attitude of the 1-s mean specific force. Compare
// ns_per_sample with BM_FlightPerImuEpoch/10/1 (filter and smoother per
// IMU epoch); the target is under 5 %.
static void BM_HookTrpLut(benchmark::State& state) {
  CalibrationDocument d;
  d.method = CalibrationMethod::Lut;
  d.lut = build_lut(synthesised_averages(), trp_options());
  const CalibrationHook hook = make_calibration_hook(d, 0.005);
  const std::vector<ImuSample> in = flight_like_samples(1 << 16);
  long n = 0;
  double t_offset = 0.0;  // time keeps increasing across iterations (no restart)
  for (auto _ : state) {
    for (const ImuSample& x : in) {
      ImuSample s = x;
      s.time_s += t_offset;
      hook.correct(s, 0.0, 0.0);
      benchmark::DoNotOptimize(s.dv_mps);
    }
    t_offset += static_cast<double>(in.size()) * 0.005;
    n += static_cast<long>(in.size());
  }
  state.counters["ns_per_sample"] =
      benchmark::Counter(static_cast<double>(n) * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_HookTrpLut);

static void BM_ApplyThermalBssc(benchmark::State& state) {
  CalibrationDocument d;
  d.method = CalibrationMethod::Thermal;
  ThermalCalibration t;
  t.model = "bssc";
  t.parameter_names = bsc_parameter_names(true);
  t.degree = 2;
  t.ref_c = 25.0;
  t.temp_min_c = 10.0;
  t.temp_max_c = 40.0;
  for (std::size_t j = 0; j < 12; ++j) t.coeffs.push_back({1e-5, 1e-7, 1e-9});
  d.thermal = t;
  apply_benchmark(state, d);
}
BENCHMARK(BM_ApplyThermalBssc);

static void BM_ApplyBsc(benchmark::State& state) {
  CalibrationDocument d;
  d.method = CalibrationMethod::Bsc;
  BscResult r;
  r.accel.bias_mps2 = Eigen::Vector3d(1e-4, 2e-4, -1e-4);
  r.accel.scale = Eigen::Vector3d(4e-5, -3e-5, 5e-5);
  r.accel.nonorth_rad = Eigen::Vector3d(3e-5, -2e-5, 1e-5);
  d.bsc = r;
  apply_benchmark(state, d);
}
BENCHMARK(BM_ApplyBsc);
