// The closed-loop 24-state gravimetry filter on simulated flights: recovery
// of a gravity disturbance, σ consistent with the error, updates at the exact
// fix epochs (split IMU intervals), outlier gating, outages, zero-velocity
// updates, covariance rate not changing the product, bad input refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "engine/earth/earth.hpp"
#include "engine/core/units.hpp"
#include "engine/estimation/gravity_filter.hpp"
#include "engine/nav/error_state.hpp"
#include "engine/nav/gnss_observation.hpp"
#include "engine/nav/mechanization.hpp"
#include "engine/nav/transition_accumulator.hpp"
#include "engine/processing/processing_config.hpp"

using namespace strapgrav;
using Eigen::Vector3d;

namespace {

/// Navigation-grade sensor noise: the filter's model of the sensor profile
/// (the one definition, sensors/imu_error_model.cpp).
SensorNoise navigation_grade_noise() {
  return filter_sensor_noise(filter_imu_model("navigation-grade"));
}

/// A smooth gravity-disturbance field over the survey area.
class WavyField final : public DisturbanceField {
 public:
  Vector3d disturbance_ned(double lat, double lon, double /*h*/) const override {
    const double n_m = (lat - kLat0) * 6.37e6;
    const double e_m = (lon - kLon0) * 6.37e6 * std::cos(kLat0);
    // Wavelengths of 15–30 km: what survives upward continuation to 3 km.
    return {4.0 * kMgal_mps2 * std::cos(2.0 * M_PI * n_m / 27e3 + 0.3),
            3.0 * kMgal_mps2 * std::sin(2.0 * M_PI * e_m / 21e3),
            12.0 * kMgal_mps2 * std::sin(2.0 * M_PI * n_m / 30e3) +
                5.0 * kMgal_mps2 * std::cos(2.0 * M_PI * (n_m + e_m) / 16e3)};
  }
  static constexpr double kLat0 = 50.0 * M_PI / 180.0;
  static constexpr double kLon0 = 10.0 * M_PI / 180.0;
};

struct SimOptions {
  double duration_s = 900.0;
  double turn_at_s = 420.0;      // start of the 180° turn, s of flight
  double parked_s = 0.0;         // static at the start
  double imu_rate_hz = 200.0;
  bool sensor_errors = true;     // white noise and (unless overridden) biases
  Vector3d accel_bias = Vector3d(20e-6, -15e-6, 0.0) * 9.81;  // z bias ≡ δg_D: left out
  Vector3d gyro_bias = Vector3d(0.002, -0.003, 0.002) * (M_PI / 180.0) / 3600.0;
  bool white_noise = true;
  Vector3d lever_b{0.8, -0.4, -1.6};
  double gnss_sigma_h = 0.01, gnss_sigma_v = 0.02, gnss_sigma_vel = 0.005;
  unsigned seed = 1;
};

struct Truth {
  double t;
  NavState nav;
};

struct Sim {
  std::vector<ImuSample> imu;
  std::vector<GnssFix> gnss;
  std::vector<Truth> truth;  // at every IMU epoch and fix epoch, time-ordered
  NavState start;
  Vector3d accel_bias{0.0, 0.0, 0.0};
  Vector3d gyro_bias{0.0, 0.0, 0.0};

  [[nodiscard]] const NavState& truth_at(double t) const {
    auto it = std::lower_bound(truth.begin(), truth.end(), t - 1e-9,
                               [](const Truth& a, double x) { return a.t < x; });
    if (it == truth.end() || std::abs(it->t - t) > 1e-9)
      throw std::runtime_error("no truth at t = " + std::to_string(t));
    return it->nav;
  }
};

/// Specific force and angular rate of one IMU interval, body.
struct Kinematics {
  Vector3d f_b;   ///< specific force
  Vector3d w_ib;  ///< angular rate
};

/// The commanded kinematics of the interval at flight time tau from the
/// state s: at rest when parked, the survey profile otherwise (advances
/// the commanded track heading chi).
Kinematics commanded_kinematics(const NavState& s, double tau, double dt, double v0,
                                const SimOptions& o, const GravityModel& gravity, double& chi) {
  Vector3d f_b;
  Vector3d w_ib;
  const Eigen::Matrix3d c_bn = s.q_nb.toRotationMatrix();
  const Vector3d w_in = earth::earth_rate_ned(s.lat_rad) +
                        earth::transport_rate_ned(s.lat_rad, s.h_m, s.vel_ned_mps);
  const Vector3d g_true = gravity.gravity_ned(s.lat_rad, s.lon_rad, s.h_m);
  if (tau < 0.0) {  // parked: at rest on the ground (3000 m plateau)
    f_b = c_bn.transpose() * (-g_true);
    w_ib = c_bn.transpose() * earth::earth_rate_ned(s.lat_rad);
  } else {
    // Survey profile: a line north, a 180° flat turn of 90 s at turn_at_s,
    // a line south; turbulence on the speed, the height and the attitude.
    const double ramp = o.parked_s > 0.0 ? std::min(1.0, tau / 60.0) : 1.0;
    const double a_along = (o.parked_s > 0.0 && tau < 60.0)
                               ? v0 / 60.0
                               : 0.15 * std::sin(2.0 * M_PI * tau / 37.0) +
                                     0.05 * std::sin(2.0 * M_PI * tau / 11.0);
    const double in_turn = tau - o.turn_at_s;
    const double r_cmd = (in_turn >= 0.0 && in_turn < 90.0) ? M_PI / 90.0 : 0.0;
    const double speed = s.vel_ned_mps.head<2>().norm();
    const double a_d = -0.002 * (3000.0 - s.h_m) - 0.1 * s.vel_ned_mps.z() +  // altitude hold
                       ramp * (0.3 * std::sin(2.0 * M_PI * tau / 23.0) +
                               0.2 * std::sin(2.0 * M_PI * tau / 7.0));
    const Vector3d a_n(a_along * std::cos(chi) - speed * r_cmd * std::sin(chi),
                       a_along * std::sin(chi) + speed * r_cmd * std::cos(chi), a_d);
    const Vector3d f_n = a_n - g_true +
                         (2.0 * earth::earth_rate_ned(s.lat_rad) +
                          earth::transport_rate_ned(s.lat_rad, s.h_m, s.vel_ned_mps))
                             .cross(s.vel_ned_mps);
    f_b = c_bn.transpose() * f_n;
    const Vector3d e = earth::quaternion_to_euler(s.q_nb);
    const double roll_c = ramp * 0.03 * std::sin(2.0 * M_PI * tau / 17.0);
    const double pitch_c = ramp * 0.02 * std::sin(2.0 * M_PI * tau / 29.0);
    double dyaw = chi - e.z();
    dyaw = std::remainder(dyaw, 2.0 * M_PI);
    const double phid = (roll_c - e.x()) * 2.0;  // follow the commands
    const double thd = (pitch_c - e.y()) * 2.0;
    const double psid = r_cmd + 2.0 * dyaw;
    const double sp = std::sin(e.x()), cp = std::cos(e.x());
    const double st = std::sin(e.y()), ct = std::cos(e.y());
    const Vector3d w_nb(phid - psid * st, thd * cp + psid * sp * ct, -thd * sp + psid * cp * ct);
    w_ib = w_nb + c_bn.transpose() * w_in;
    chi += r_cmd * dt;
  }
  return {f_b, w_ib};
}

/// The GNSS fix of the antenna at the true state `at` (angular rate omega),
/// with white noise on the position and the velocity.
GnssFix antenna_fix(const NavState& at, const Vector3d& omega, const SimOptions& o,
                    std::mt19937& rng, std::normal_distribution<double>& g) {
  const Vector3d l_n = at.q_nb * o.lever_b;
  const auto ant = earth::offset_by_ned({at.lat_rad, at.lon_rad, at.h_m}, l_n);
  const Vector3d noise_n(g(rng) * o.gnss_sigma_h, g(rng) * o.gnss_sigma_h, g(rng) * o.gnss_sigma_v);
  const auto ant_noisy = earth::offset_by_ned(ant, noise_n);
  GnssFix fx;
  fx.time_s = at.time_s;
  fx.lat_rad = ant_noisy.lat_rad;
  fx.lon_rad = ant_noisy.lon_rad;
  fx.h_m = ant_noisy.h_m;
  fx.vel_ned_mps = antenna_velocity(at, omega, o.lever_b) +
                   Vector3d(g(rng), g(rng), g(rng)) * o.gnss_sigma_vel;
  fx.sigma_pos_ned_m = Vector3d(o.gnss_sigma_h, o.gnss_sigma_h, o.gnss_sigma_v);
  fx.sigma_vel_ned_mps = Vector3d::Constant(o.gnss_sigma_vel);
  return fx;
}

/// Flight generator: commanded kinematics (along-track acceleration, flat
/// turns, roll and pitch oscillations, altitude hold) turned into exact
/// constant-rate increments by inverse mechanization, integrated with the
/// true gravity γ + δg; the IMU gets biases and white noise, the GNSS the
/// antenna position and velocity with white noise. Fix epochs fall inside
/// IMU intervals and the truth is split there exactly as the filter does.
Sim simulate(const SimOptions& o) {
  Sim sim;
  const WavyField field;
  const DisturbedGravityModel gravity(field);
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const SensorNoise noise = navigation_grade_noise();
  if (o.sensor_errors) {
    sim.accel_bias = o.accel_bias;
    sim.gyro_bias = o.gyro_bias;
  }
  NavState s;
  s.time_s = 1000.0023;
  s.lat_rad = WavyField::kLat0;
  s.lon_rad = WavyField::kLon0;
  s.h_m = 3000.0;
  const double v0 = 95.0;
  s.vel_ned_mps = o.parked_s > 0.0 ? Vector3d::Zero() : Vector3d(v0, 0.0, 0.0);
  s.q_nb = earth::euler_to_quaternion(0.0, 0.0, 0.0);
  sim.start = s;
  sim.truth.push_back({s.time_s, s});
  const double dt = 1.0 / o.imu_rate_hz;
  const int n = static_cast<int>(std::lround(o.duration_s * o.imu_rate_hz));
  double chi = 0.0;  // commanded track heading
  ImuSample prev_true;
  bool have_prev = false;
  double next_fix = std::ceil(s.time_s);
  for (int k = 1; k <= n; ++k) {
    const double t_end = sim.start.time_s + k * dt;
    const double tau = t_end - 0.5 * dt - sim.start.time_s - o.parked_s;  // flight time
    const Kinematics kin = commanded_kinematics(s, tau, dt, v0, o, gravity, chi);
    const Vector3d& f_b = kin.f_b;
    const Vector3d& w_ib = kin.w_ib;
    ImuSample tru;
    tru.time_s = t_end;
    tru.dv_mps = f_b * dt;
    tru.dtheta_rad = w_ib * dt;
    // Truth, split at the fix epochs inside the interval.
    ImuSample rest = tru;
    double t_cur = s.time_s;
    auto emit_fix = [&](const NavState& at, const Vector3d& omega) {
      sim.gnss.push_back(antenna_fix(at, omega, o, rng, g));
    };
    while (next_fix < t_end - 1e-6) {
      const double a = (next_fix - t_cur) / (t_end - t_cur);
      ImuSample part = rest;
      part.time_s = next_fix;
      part.dv_mps = a * rest.dv_mps;
      part.dtheta_rad = a * rest.dtheta_rad;
      rest.dv_mps -= part.dv_mps;
      rest.dtheta_rad -= part.dtheta_rad;
      s = mechanize(s, have_prev ? prev_true : part, part, gravity);
      prev_true = part;
      have_prev = true;
      t_cur = next_fix;
      sim.truth.push_back({s.time_s, s});
      emit_fix(s, w_ib);
      next_fix += 1.0;
    }
    s = mechanize(s, have_prev ? prev_true : rest, rest, gravity);
    prev_true = rest;
    have_prev = true;
    sim.truth.push_back({s.time_s, s});
    if (std::abs(next_fix - t_end) <= 1e-6) {
      emit_fix(s, w_ib);
      next_fix += 1.0;
    }
    // Measured increments: + bias + white noise.
    ImuSample meas = tru;
    meas.dv_mps += sim.accel_bias * dt;
    meas.dtheta_rad += sim.gyro_bias * dt;
    if (o.sensor_errors && o.white_noise) {
      meas.dv_mps += Vector3d(g(rng), g(rng), g(rng)) * noise.vrw_mps_per_sqrts * std::sqrt(dt);
      meas.dtheta_rad += Vector3d(g(rng), g(rng), g(rng)) * noise.arw_rad_per_sqrts * std::sqrt(dt);
    }
    sim.imu.push_back(meas);
  }
  return sim;
}

GravityFilterConfig filter_config(const SimOptions& o) {
  GravityFilterConfig c;
  c.model.sensor = navigation_grade_noise();
  c.lever_arm_b_m = o.lever_b;
  c.initial.attitude_ned_rad = Vector3d(2e-4, 2e-4, 2e-3);
  c.initial.position_ned_m = Vector3d::Constant(0.05);
  c.initial.velocity_ned_mps = Vector3d::Constant(0.02);
  c.max_imu_interval_s = 2.5 / o.imu_rate_hz;
  return c;
}

/// The initial estimate: truth with a small attitude error.
NavState initial_estimate(const Sim& sim) {
  NavState s = sim.start;
  ErrorVector dx = ErrorVector::Zero();
  dx.segment<3>(es::kAtt) = Vector3d(1e-4, -1e-4, 1e-3);
  AuxiliaryState aux;
  add_error(dx, s, aux);
  return s;
}

struct FilterRun {
  std::vector<FilterEpoch> smoothed;
  std::vector<FilterEpoch> filtered;
  FilterStatistics stats;
  std::vector<RejectedMeasurement> rejected;
};

/// Feed the data in time order (a fix before the sample that contains it).
FilterRun run_filter(const Sim& sim, const GravityFilterConfig& cfg, const std::vector<GnssFix>& gnss,
               const std::vector<TimeInterval>& statics = {}) {
  GravityFilter f(cfg, initial_estimate(sim));
  for (const auto& iv : statics) f.add_static_interval(iv);
  FilterRun r;
  f.set_filtered_sink([&](const FilterEpoch& e) { r.filtered.push_back(e); });
  std::size_t g = 0;
  for (const ImuSample& s : sim.imu) {
    while (g < gnss.size() && gnss[g].time_s <= s.time_s) f.add_gnss(gnss[g++]);
    f.add_imu(s);
  }
  f.smooth([&](const FilterEpoch& e) { r.smoothed.push_back(e); });
  r.stats = f.statistics();
  r.rejected = f.rejected();
  return r;
}

double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}


/// Errors of the smoothed δg against the truth on the survey lines (the
/// first 120 s and the turn excluded): raw, and both low-passed by the
/// 120 s Gaussian (σ_t = 22.5 s) of the product.
struct GravityErrors {
  std::vector<double> t, d, n, e, sigma_d, combined_d, ratio_n, ratio_e;
  double rms_d = 0, rms_n = 0, rms_e = 0, lowpass_rms_d = 0, nees_d = 0, rms_combined_d = 0;
  double nees_n = 0, nees_e = 0;
};

GravityErrors gravity_errors(const Sim& sim, const SimOptions& o, const FilterRun& r) {
  const WavyField field;
  GravityErrors g;
  for (const FilterEpoch& ep : r.smoothed) {
    const double tf = ep.time_s - sim.start.time_s;
    if (tf < 120.0 || (tf > o.turn_at_s - 30.0 && tf < o.turn_at_s + 120.0)) continue;
    const NavState& tr = sim.truth_at(ep.time_s);
    const Vector3d err = ep.aux.gravity_disturbance() - field.disturbance_ned(tr.lat_rad, tr.lon_rad, tr.h_m);
    g.t.push_back(tf);
    g.n.push_back(err.x() / kMgal_mps2);
    g.e.push_back(err.y() / kMgal_mps2);
    g.d.push_back(err.z() / kMgal_mps2);
    g.sigma_d.push_back(ep.sigma(es::kDg + 2) / kMgal_mps2);
    g.ratio_n.push_back(err.x() / ep.sigma(es::kDg));
    g.ratio_e.push_back(err.y() / ep.sigma(es::kDg + 1));
    // δĝ_D − b̂_z: the combination the data determine (true b_z = 0).
    g.combined_d.push_back((err.z() - ep.aux.accel_bias_mps2.z()) / kMgal_mps2);
  }
  std::vector<double> ratio, lp;
  for (std::size_t i = 0; i < g.t.size(); ++i) ratio.push_back(g.d[i] / g.sigma_d[i]);
  for (std::size_t i = 0; i < g.t.size(); ++i) {
    double sw = 0.0, sx = 0.0;
    for (std::size_t j = 0; j < g.t.size(); ++j) {
      if (std::abs(g.t[j] - g.t[i]) > 120.0) continue;
      const double w = std::exp(-0.5 * std::pow((g.t[j] - g.t[i]) / 22.5, 2));
      sw += w;
      sx += w * g.d[j];
    }
    // Only where the window lies on one line.
    const double tf = g.t[i];
    if ((tf > 190.0 && tf < o.turn_at_s - 100.0) || tf > o.turn_at_s + 190.0) lp.push_back(sx / sw);
  }
  g.rms_d = rms(g.d);
  g.rms_n = rms(g.n);
  g.rms_e = rms(g.e);
  g.lowpass_rms_d = rms(lp);
  g.nees_d = rms(ratio);
  g.nees_n = rms(g.ratio_n);
  g.nees_e = rms(g.ratio_e);
  g.rms_combined_d = rms(g.combined_d);
  return g;
}

}  // namespace

// Error-free sensors and GNSS, a filter model with almost no sensor noise:
// the smoothed gravity disturbance equals the truth (the filter and the
// smoother are exact), every GNSS update happens at its fix epoch (the IMU
// intervals are split there), and the navigation follows the truth to mm.
TEST(GravityFilter, ErrorFreeDataRecoveredExactly) {
  SimOptions o;
  o.sensor_errors = false;
  o.gnss_sigma_h = o.gnss_sigma_v = o.gnss_sigma_vel = 1e-4;
  const Sim sim = simulate(o);
  auto cfg = filter_config(o);
  cfg.model.states.ba[2] = false;  // b_a,z ≡ δg_D on a level flight: calibrated
  cfg.model.sensor.vrw_mps_per_sqrts = 1e-7;
  cfg.model.sensor.arw_rad_per_sqrts = 1e-9;
  const FilterRun r = run_filter(sim, cfg, sim.gnss);
  const GravityErrors g = gravity_errors(sim, o, r);
  ASSERT_GT(g.t.size(), 600u);
  RecordProperty("dgd_rms_mgal", std::to_string(g.rms_d));
  EXPECT_LT(g.rms_d, 0.1);
  // The horizontal components trade off against tilt and b_a,x/y (one turn
  // only): prior-limited even on error-free data.
  EXPECT_LT(g.rms_n, 2.0);
  EXPECT_LT(g.rms_e, 2.0);
  for (const FilterEpoch& e : r.smoothed) {
    const NavErrorVector ne = navigation_error(e.nav, sim.truth_at(e.time_s));
    EXPECT_LT(ne.head<3>().norm(), 0.002) << e.time_s;
    EXPECT_LT(ne.segment<3>(3).norm(), 1e-4) << e.time_s;
  }
  // Splitting: the fixes lie inside IMU intervals; each update at its epoch.
  EXPECT_EQ(r.stats.position_updates, sim.gnss.size());
  EXPECT_EQ(r.stats.velocity_updates, sim.gnss.size());
  EXPECT_EQ(r.stats.split_samples, sim.gnss.size());
  std::size_t at_fix = 0;
  for (const FilterEpoch& e : r.smoothed)
    if (e.measurements & static_cast<std::uint8_t>(MeasurementKind::kPosition)) {
      EXPECT_NEAR(e.time_s - std::round(e.time_s), 0.0, 1e-9);
      ++at_fix;
    }
  EXPECT_EQ(at_fix, sim.gnss.size());
  EXPECT_TRUE(r.rejected.empty());
}

// Navigation-grade sensor errors (biases, VRW, ARW) and PPK GNSS noise on a
// 15-minute survey flight (line, 180° turn, line, turbulence): the smoothed
// δg_D error is at the noise level, the reported σ consistent with it, and
// the horizontal accelerometer biases are found.
TEST(GravityFilter, NavigationGradeWithConsistentSigma) {
  SimOptions o;
  const Sim sim = simulate(o);
  auto cfg = filter_config(o);
  cfg.model.states.ba[2] = false;
  const FilterRun r = run_filter(sim, cfg, sim.gnss);
  const GravityErrors g = gravity_errors(sim, o, r);
  RecordProperty("dgd_rms_mgal", std::to_string(g.rms_d));
  RecordProperty("dgd_lowpass120_rms_mgal", std::to_string(g.lowpass_rms_d));
  RecordProperty("dgd_error_over_sigma_rms", std::to_string(g.nees_d));
  EXPECT_LT(g.rms_d, 1.5) << "smoothed, unfiltered δg_D error RMS, mGal";
  EXPECT_LT(g.lowpass_rms_d, 1.0) << "after the 120 s low-pass, mGal";
  EXPECT_GT(g.nees_d, 0.5);
  EXPECT_LT(g.nees_d, 2.0);
  // Horizontal components: weakly separated from b_a,x/y on a short flight
  // (one turn); σ of several mGal, consistent with the error.
  EXPECT_LT(g.rms_n, 8.0);
  EXPECT_LT(g.rms_e, 8.0);
  EXPECT_GT(g.nees_n, 0.2);
  EXPECT_LT(g.nees_n, 2.0);
  EXPECT_GT(g.nees_e, 0.2);
  EXPECT_LT(g.nees_e, 2.0);
  // Consecutive smoothed δg_D errors (1 s apart) are strongly correlated:
  // the lag-one correlation from Cov(δg_k, δg_{k+1}).
  double rho_sum = 0.0;
  for (std::size_t i = 0; i + 1 < r.smoothed.size(); ++i)
    rho_sum += r.smoothed[i].gravity_lag_covariance(2, 2) /
               (r.smoothed[i].sigma(es::kDg + 2) * r.smoothed[i + 1].sigma(es::kDg + 2));
  const double rho = rho_sum / static_cast<double>(r.smoothed.size() - 1);
  RecordProperty("dgd_lag1_error_correlation", std::to_string(rho));
  EXPECT_GT(rho, 0.9);
  EXPECT_LT(rho, 1.0 + 1e-9);
  EXPECT_EQ(r.smoothed.back().gravity_lag_covariance.norm(), 0.0);
  const FilterEpoch& last = r.smoothed.back();
  EXPECT_NEAR(last.aux.accel_bias_mps2.x(), sim.accel_bias.x(), 4.0 * last.sigma(es::kBa));
  EXPECT_NEAR(last.aux.accel_bias_mps2.y(), sim.accel_bias.y(), 4.0 * last.sigma(es::kBa + 1));
  EXPECT_LT(last.sigma(es::kBa), 0.5 * cfg.model.sensor.accel_bias.sigma);
}

// With b_a,z estimated too (the default) the flight mean of δg_D and the
// z bias cannot be separated (METHODS.md: "ba_z + dg_d"): σ(δg_D) stays at
// the prior-split level, while the combination δĝ_D − b̂_z the data do
// determine matches the truth.
TEST(GravityFilter, VerticalGravityAndZBiasInseparable) {
  SimOptions o;
  const Sim sim = simulate(o);
  const auto cfg = filter_config(o);
  const FilterRun r = run_filter(sim, cfg, sim.gnss);
  const GravityErrors g = gravity_errors(sim, o, r);
  double mean_sigma = 0.0;
  for (double s : g.sigma_d) mean_sigma += s / static_cast<double>(g.sigma_d.size());
  RecordProperty("dgd_minus_baz_rms_mgal", std::to_string(g.rms_combined_d));
  EXPECT_GT(mean_sigma, 3.0);
  EXPECT_LT(g.rms_combined_d, 1.5);
}

// Error-free sensors: the filter is exact up to the GNSS noise; the
// covariance rate (10 Hz vs 50 Hz vs the exact product) changes the smoothed
// δg by less than 0.05 mGal.
TEST(GravityFilter, CovarianceRateDoesNotChangeTheProduct) {
  SimOptions o;
  o.duration_s = 400.0;
  o.turn_at_s = 200.0;
  o.sensor_errors = false;
  const Sim sim = simulate(o);
  auto cfg = filter_config(o);
  const FilterRun r10 = run_filter(sim, cfg, sim.gnss);
  cfg.covariance_interval_s = 0.02;
  const FilterRun r50 = run_filter(sim, cfg, sim.gnss);
  cfg.covariance_interval_s = 0.1;
  cfg.transition = TransitionMode::kProduct;
  const FilterRun rex = run_filter(sim, cfg, sim.gnss);
  ASSERT_EQ(r10.smoothed.size(), r50.smoothed.size());
  ASSERT_EQ(r10.smoothed.size(), rex.smoothed.size());
  double worst50 = 0.0, worstex = 0.0;
  for (std::size_t i = 0; i < r10.smoothed.size(); ++i) {
    ASSERT_EQ(r10.smoothed[i].time_s, r50.smoothed[i].time_s);
    worst50 = std::max(worst50, (r10.smoothed[i].aux.gravity_disturbance() -
                                 r50.smoothed[i].aux.gravity_disturbance()).norm());
    worstex = std::max(worstex, (r10.smoothed[i].aux.gravity_disturbance() -
                                 rex.smoothed[i].aux.gravity_disturbance()).norm());
  }
  RecordProperty("max_change_10_vs_50hz_mgal", std::to_string(worst50 / kMgal_mps2));
  RecordProperty("max_change_mean_vs_product_mgal", std::to_string(worstex / kMgal_mps2));
  EXPECT_LT(worst50, 0.05 * kMgal_mps2);
  EXPECT_LT(worstex, 0.05 * kMgal_mps2);
  EXPECT_GT(r50.stats.covariance_epochs, 4 * r10.stats.covariance_epochs);
}

// Injected outliers are rejected and reported; a 30 s outage lets the
// filtered σ grow and the smoother bridges it.
TEST(GravityFilter, OutliersRejectedAndOutageBridged) {
  SimOptions o;
  o.duration_s = 400.0;
  o.turn_at_s = 250.0;
  const Sim sim = simulate(o);
  const auto cfg = filter_config(o);
  std::vector<GnssFix> gnss;
  const double t0 = sim.start.time_s;
  for (GnssFix f : sim.gnss) {
    const double t = f.time_s - t0;
    if (t > 200.0 && t < 230.0) continue;  // outage
    if (std::abs(f.time_s - std::round(t0 + 150.0)) < 1e-6) f.h_m += 3.0;          // 3 m outlier
    if (std::abs(f.time_s - std::round(t0 + 300.0)) < 1e-6) f.vel_ned_mps.x() += 0.5;  // velocity outlier
    gnss.push_back(f);
  }
  const FilterRun r = run_filter(sim, cfg, gnss);
  ASSERT_EQ(r.rejected.size(), 2u);
  EXPECT_EQ(r.rejected[0].kind, MeasurementKind::kPosition);
  EXPECT_NEAR(r.rejected[0].time_s, std::round(t0 + 150.0), 1e-9);
  EXPECT_GT(r.rejected[0].chi2, 1000.0);
  EXPECT_NEAR(r.rejected[0].innovation.z(), 3.0, 0.1);  // predicted − measured, D: h up ⇒ ν_D > 0
  EXPECT_EQ(r.rejected[1].kind, MeasurementKind::kVelocity);
  EXPECT_EQ(r.stats.rejected, 2u);
  // σ of δr_N before, inside and after the gap (filtered), and smoothed.
  auto at = [&](const std::vector<FilterEpoch>& v, double t) -> const FilterEpoch& {
    return *std::min_element(v.begin(), v.end(), [&](const FilterEpoch& a, const FilterEpoch& b) {
      return std::abs(a.time_s - t) < std::abs(b.time_s - t);
    });
  };
  const double before = at(r.filtered, t0 + 199.0).sigma(es::kPos);
  const double inside = at(r.filtered, t0 + 229.0).sigma(es::kPos);
  const double smoothed = at(r.smoothed, t0 + 215.0).sigma(es::kPos);
  const double filtered_mid = at(r.filtered, t0 + 215.0).sigma(es::kPos);
  EXPECT_GT(inside, 3.0 * before);
  EXPECT_LT(smoothed, filtered_mid);
  const NavState& tr = sim.truth_at(at(r.smoothed, t0 + 215.0).time_s);
  EXPECT_LT(navigation_error(at(r.smoothed, t0 + 215.0).nav, tr).head<3>().norm(), 0.3);
}

// A parked start with zero-velocity updates, then take-off: the ZUPTs hold
// the velocity, and with zero-rate updates the heading converges by
// gyrocompassing inside the filter.
TEST(GravityFilter, ZeroVelocityAndZeroRateUpdatesOnStaticPeriod) {
  SimOptions o;
  o.duration_s = 300.0;
  o.parked_s = 240.0;
  const Sim sim = simulate(o);
  auto cfg = filter_config(o);
  cfg.initial.attitude_ned_rad = Vector3d(2e-4, 2e-4, 1e-2);
  const TimeInterval parked{sim.start.time_s, sim.start.time_s + 235.0};
  std::vector<GnssFix> late;  // no GNSS on the ground
  for (const auto& f : sim.gnss)
    if (f.time_s > parked.t1_s) late.push_back(f);
  const FilterRun plain = run_filter(sim, cfg, late, {parked});
  cfg.use_zaru = true;
  const FilterRun zaru = run_filter(sim, cfg, late, {parked});
  EXPECT_GE(plain.stats.zupt_updates, 230u);
  EXPECT_EQ(plain.stats.zaru_updates, 0u);
  EXPECT_GE(zaru.stats.zaru_updates, 230u);
  auto filtered_at = [&](const FilterRun& r, double t) -> const FilterEpoch& {
    for (const auto& e : r.filtered)
      if (e.time_s >= t) return e;
    return r.filtered.back();
  };
  const FilterEpoch& p = filtered_at(plain, parked.t1_s - 1.0);
  const FilterEpoch& z = filtered_at(zaru, parked.t1_s - 1.0);
  EXPECT_LT(p.nav.vel_ned_mps.norm(), 0.01);
  EXPECT_LT(p.sigma(es::kVel), 0.01);
  // Gyrocompassing through the ZUPTs (Earth-rate coupling of the full
  // model) brings ψ_D from 10 mrad to about 1 mrad; the zero-rate updates
  // (noise ARW/√T per second ≫ the Earth-rate signal) add a little.
  EXPECT_LT(p.sigma(es::kAtt + 2), 2e-3);
  EXPECT_LT(z.sigma(es::kAtt + 2), 0.95 * p.sigma(es::kAtt + 2)) << "ZARU adds information";
  for (const FilterEpoch* e : {&p, &z}) {
    const double yaw_err = navigation_error(e->nav, sim.truth_at(e->time_s))(8);
    EXPECT_LT(std::abs(yaw_err), 3.0 * e->sigma(es::kAtt + 2));
  }
}

// Bad input is refused with the time named.
TEST(GravityFilter, RefusesBadInput) {
  SimOptions o;
  o.duration_s = 5.0;
  const Sim sim = simulate(o);
  const auto cfg = filter_config(o);
  {
    GravityFilter f(cfg, sim.start);
    f.add_imu(sim.imu[0]);
    EXPECT_THROW(f.add_imu(sim.imu[0]), std::invalid_argument);  // duplicated time
    ImuSample nan = sim.imu[1];
    nan.dv_mps.x() = std::nan("");
    EXPECT_THROW(f.add_imu(nan), std::invalid_argument);
    ImuSample gap = sim.imu[10];
    try {
      f.add_imu(gap);
      ADD_FAILURE() << "gap accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("gap"), std::string::npos) << e.what();
    }
    GnssFix fx = sim.gnss[0];
    fx.sigma_pos_ned_m.x() = 0.0;  // zero σ would give NaN
    EXPECT_THROW(f.add_gnss(fx), std::invalid_argument);
    GnssFix old = sim.gnss[0];
    old.time_s = sim.start.time_s - 1.0;
    EXPECT_THROW(f.add_gnss(old), std::invalid_argument);
    EXPECT_NO_THROW(f.add_gnss(sim.gnss[0]));
    EXPECT_THROW(f.add_gnss(sim.gnss[0]), std::invalid_argument);  // duplicated fix
    EXPECT_THROW(f.add_static_interval({5.0, 4.0}), std::invalid_argument);
  }
  GravityFilterConfig bad = cfg;
  bad.covariance_interval_s = 0.0;
  EXPECT_THROW(GravityFilter(bad, sim.start), std::invalid_argument);
  NavState unnorm = sim.start;
  unnorm.q_nb.coeffs() *= 2.0;
  EXPECT_THROW(GravityFilter(cfg, unnorm), std::invalid_argument);
  GravityFilter f(cfg, sim.start);
  f.smooth([](const FilterEpoch&) {});
  EXPECT_THROW(f.add_imu(sim.imu[0]), std::logic_error);
}

// Spilled smoother storage gives the same product as in-memory storage.
TEST(GravityFilter, SpilledSmootherIdentical) {
  SimOptions o;
  o.duration_s = 120.0;
  const Sim sim = simulate(o);
  auto cfg = filter_config(o);
  cfg.store_interval_s = 0.0;  // every covariance epoch
  const FilterRun mem = run_filter(sim, cfg, sim.gnss);
  cfg.storage.memory_budget_bytes = 100 * RtsSmoother<kNumErrorStates, detail::StoredNominal>::kRecordBytes;
  const FilterRun disk = run_filter(sim, cfg, sim.gnss);
  EXPECT_GT(disk.stats.spilled_epochs, 1000u);
  EXPECT_EQ(mem.stats.spilled_epochs, 0u);
  ASSERT_EQ(mem.smoothed.size(), disk.smoothed.size());
  EXPECT_EQ(mem.smoothed.size(), mem.stats.stored_epochs);
  for (std::size_t i = 0; i < mem.smoothed.size(); ++i) {
    EXPECT_EQ(mem.smoothed[i].time_s, disk.smoothed[i].time_s);
    EXPECT_EQ((mem.smoothed[i].aux.to_vector() - disk.smoothed[i].aux.to_vector()).norm(), 0.0);
    EXPECT_EQ((mem.smoothed[i].sigma - disk.smoothed[i].sigma).norm(), 0.0);
  }
}

