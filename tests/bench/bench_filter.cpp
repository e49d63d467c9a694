// Cost of the filter: mechanization per IMU epoch, covariance prediction per
// covariance epoch, GNSS update, smoother per stored epoch, and whole flights
// (filter + smoother) per IMU epoch with peak memory.
//
// The flights are an analytic trajectory: constant velocity eastward along
// the equator at 3000 m, body axes fixed in NED, so the exact increments are
// constant and the truth is closed-form (lon = lon0 + v t/(N+h)); GNSS at
// 1 Hz from that truth. Long flights need no stored data.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cmath>
#include <vector>

#include "engine/earth/earth.hpp"
#include "engine/nav/error_model_config.hpp"
#include "engine/nav/error_state.hpp"
#include "engine/nav/error_state_model.hpp"
#include "engine/nav/gnss_observation.hpp"
#include "engine/nav/initial_uncertainty.hpp"
#include "engine/estimation/gravity_filter.hpp"
#include "engine/estimation/kalman_filter.hpp"
#include "engine/nav/mechanization.hpp"
#include "engine/nav/transition_accumulator.hpp"
#include "engine/estimation/rts_smoother.hpp"
#include "engine/processing/processing_config.hpp"

using namespace strapgrav;
using Eigen::Vector3d;

namespace {

constexpr double kImuRate = 300.0;
constexpr double kSpeed = 100.0;
constexpr double kHeight = 3000.0;
constexpr double kT0 = 1000.0;

/// The error model with the navigation-grade sensor noise (its profile's).
ErrorModelConfig navigation_grade_model() {
  ErrorModelConfig c;
  c.sensor = filter_sensor_noise(filter_imu_model("navigation-grade"));
  return c;
}

/// The analytic equator flight.
struct EquatorFlight {
  double rn = earth::radii(0.0).prime_vertical_m + kHeight;
  Eigen::Quaterniond q = earth::euler_to_quaternion(0.0, 0.0, M_PI / 2);
  ImuSample increment(double t_end) const {
    const double dt = 1.0 / kImuRate;
    const Vector3d v(0.0, kSpeed, 0.0);
    const Vector3d w_in(earth::kOmegaIe_radps + kSpeed / rn, 0.0, 0.0);
    const Vector3d w_ie(earth::kOmegaIe_radps, 0.0, 0.0);
    const Vector3d f_n = -earth::normal_gravity_ned(0.0, kHeight) +
                         (2.0 * w_ie + Vector3d(kSpeed / rn, 0.0, 0.0)).cross(v);
    ImuSample s;
    s.time_s = t_end;
    s.dv_mps = q.conjugate() * f_n * dt;
    s.dtheta_rad = q.conjugate() * w_in * dt;
    return s;
  }
  NavState truth(double t) const {
    NavState s;
    s.time_s = t;
    s.lat_rad = 0.0;
    s.lon_rad = 0.1 + kSpeed * (t - kT0) / rn;
    s.h_m = kHeight;
    s.vel_ned_mps = Vector3d(0.0, kSpeed, 0.0);
    s.q_nb = q;
    return s;
  }
  GnssFix fix(double t) const {
    const NavState s = truth(t);
    GnssFix f;
    f.time_s = t;
    f.lat_rad = s.lat_rad;
    f.lon_rad = s.lon_rad;
    f.h_m = s.h_m;
    f.vel_ned_mps = s.vel_ned_mps;
    f.sigma_pos_ned_m = Vector3d(0.02, 0.02, 0.04);
    f.sigma_vel_ned_mps = Vector3d(0.01, 0.01, 0.02);
    return f;
  }
};

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

/// Runs a whole flight through GravityFilter (and the smoother).
void run_flight(benchmark::State& state, double duration_s, double store_interval_s, bool smooth) {
  const EquatorFlight flight;
  GravityFilterConfig cfg;
  cfg.model = navigation_grade_model();
  cfg.max_imu_interval_s = 2.5 / kImuRate;
  cfg.store_interval_s = store_interval_s;
  const auto n = static_cast<std::int64_t>(duration_s * kImuRate);
  std::size_t epochs = 0;
  FilterStatistics st;
  for (auto _ : state) {
    GravityFilter f(cfg, flight.truth(kT0));
    double next_fix = kT0 + 0.5;  // fixes at half seconds: split samples
    for (std::int64_t k = 1; k <= n; ++k) {
      const double t = kT0 + static_cast<double>(k) / kImuRate;
      if (next_fix <= t) {
        f.add_gnss(flight.fix(next_fix));
        next_fix += 1.0;
      }
      f.add_imu(flight.increment(t));
    }
    epochs = 0;
    if (smooth) f.smooth([&](const FilterEpoch&) { ++epochs; },
                         GravityFilter::Order::kReverse);
    st = f.statistics();
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["imu_epochs"] = static_cast<double>(n);
  state.counters["stored_epochs"] = static_cast<double>(st.stored_epochs);
  state.counters["spilled_epochs"] = static_cast<double>(st.spilled_epochs);
  state.counters["smoother_buffer_MB"] = static_cast<double>(st.smoother_buffer_bytes) / 1048576.0;
  state.counters["peak_rss_MB"] = peak_rss_mb();
  state.counters["per_imu_epoch_us"] = benchmark::Counter(
      static_cast<double>(state.iterations() * n) * 1e-6,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  benchmark::DoNotOptimize(epochs);
}

}  // namespace

/// One mechanization step (two-sample coning/sculling, GeographicLib γ).
static void BM_Mechanization(benchmark::State& state) {
  const EquatorFlight flight;
  const NormalGravityModel gravity;
  NavState s = flight.truth(kT0);
  const ImuSample inc = flight.increment(kT0 + 1.0 / kImuRate);
  ImuSample cur = inc;
  for (auto _ : state) {
    cur.time_s = s.time_s + 1.0 / kImuRate;
    s = mechanize(s, inc, cur, gravity);
    benchmark::DoNotOptimize(s);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Mechanization);

/// TransitionAccumulator::add per IMU epoch (the filter's only per-epoch
/// overhead besides the mechanization).
static void BM_AccumulatePerImuEpoch(benchmark::State& state) {
  const EquatorFlight flight;
  const ErrorModelConfig cfg = navigation_grade_model();
  TransitionAccumulator acc;
  const NavState a = flight.truth(kT0);
  NavState b = flight.truth(kT0 + 1.0 / kImuRate);
  const Vector3d dv = flight.increment(b.time_s).dv_mps;
  int k = 0;
  for (auto _ : state) {
    acc.add(a, b, dv, cfg);
    if (++k == 30) {
      acc.reset();
      k = 0;
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AccumulatePerImuEpoch);

/// One covariance epoch: Φ (third order) and Q_d from the accumulated
/// interval, P = ΦPΦᵀ + Q_d.
static void BM_PredictPerCovarianceEpoch(benchmark::State& state) {
  const EquatorFlight flight;
  const ErrorModelConfig cfg = navigation_grade_model();
  TransitionAccumulator acc;
  const NavState a = flight.truth(kT0);
  const NavState b = flight.truth(kT0 + 0.1);
  acc.add(a, b, flight.increment(b.time_s).dv_mps * 30.0, cfg);
  ErrorStateKalmanFilter kf(ErrorVector::Zero(), initial_covariance({}, cfg));
  for (auto _ : state) {
    const ErrorMatrix phi = acc.transition(cfg);
    const ErrorMatrix qd = acc.process_noise(phi, cfg);
    kf.predict(phi, qd);
    benchmark::DoNotOptimize(kf.P().data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PredictPerCovarianceEpoch);

/// One GNSS position update (Joseph form, gating).
static void BM_GnssPositionUpdate(benchmark::State& state) {
  const EquatorFlight flight;
  const ErrorModelConfig cfg = navigation_grade_model();
  const NavState nav = flight.truth(kT0);
  const ObservationMatrix3 h = observation_position(nav, Vector3d(0.5, 0.1, -1.5));
  const Eigen::Matrix3d r = Eigen::Matrix3d::Identity() * 4e-4;
  const ErrorMatrix p0 = initial_covariance({}, cfg);
  for (auto _ : state) {
    ErrorStateKalmanFilter kf(ErrorVector::Zero(), p0);
    auto res = kf.update<3>(h, Vector3d(0.01, -0.02, 0.03), r, kChi2Dof3P9999);
    benchmark::DoNotOptimize(res);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GnssPositionUpdate);

/// RTS smoother: store and backward pass, per stored epoch (24 states), in
/// memory and spilled to a temporary file.
static void BM_SmootherPerEpoch(benchmark::State& state) {
  const bool spill = state.range(0) != 0;
  const EquatorFlight flight;
  const ErrorModelConfig cfg = navigation_grade_model();
  const ErrorMatrix p0 = initial_covariance({}, cfg);
  const ErrorMatrix phi = transition_first_order(
      system_matrix(flight.truth(kT0), flight.increment(kT0).dv_mps * kImuRate, cfg), 1.0);
  constexpr int kEpochs = 2000;
  struct Payload {
    double v[25];
  };
  using Smoother = RtsSmoother<kNumErrorStates, Payload>;
  for (auto _ : state) {
    SmootherStorage storage;
    if (spill) storage.memory_budget_bytes = 64 * Smoother::kRecordBytes;
    Smoother sm(storage);
    Smoother::Epoch e;
    e.p_prior = p0;
    e.p_post = p0;
    for (int k = 0; k < kEpochs; ++k) {
      e.time_s = k;
      e.phi = phi;
      sm.add(e);
    }
    double sum = 0.0;
    sm.run([&](const Smoother::Result& r) { sum += r.sigma(0); });
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * kEpochs);
}
BENCHMARK(BM_SmootherPerEpoch)->Arg(0)->Arg(1);

/// Filter per IMU epoch over a 10-minute flight (300 Hz, covariance 10 Hz,
/// GNSS 1 Hz), without and with the smoother (epochs stored every 1 s and
/// every covariance epoch).
static void BM_FlightPerImuEpoch(benchmark::State& state) {
  run_flight(state, 600.0, static_cast<double>(state.range(0)) / 10.0, state.range(1) != 0);
}
BENCHMARK(BM_FlightPerImuEpoch)->Args({10, 0})->Args({10, 1})->Args({0, 1})->Unit(benchmark::kMillisecond);

/// The benchmark flight: 6 hours at 300 Hz (6.48 M IMU epochs),
/// filter and smoother, epochs stored every 1 s and at every covariance
/// epoch (10 Hz, spilling beyond the 512 MiB budget); and a 10-hour flight
/// for the memory bound. Args: hours, store interval in 0.1 s.
static void BM_LongFlight(benchmark::State& state) {
  run_flight(state, static_cast<double>(state.range(0)) * 3600.0,
             static_cast<double>(state.range(1)) / 10.0, true);
}
BENCHMARK(BM_LongFlight)
    ->Args({6, 10})
    ->Args({6, 0})
    ->Args({10, 0})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);
