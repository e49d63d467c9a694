// Alignment: static levelling and gyrocompassing on exact and noisy static
// data, refusal of non-static data, static-period detection (IMU alone and
// with GNSS), in-motion alignment (Wahba and GNSS-track fallback).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "engine/nav/alignment.hpp"
#include "engine/core/units.hpp"
#include "engine/earth/earth.hpp"
#include "engine/nav/gnss_observation.hpp"
#include "engine/nav/mechanization.hpp"
#include "engine/nav/sensor_noise.hpp"
#include "engine/nav/static_detector.hpp"
#include "engine/processing/processing_config.hpp"

using namespace strapgrav;
using Eigen::Vector3d;

namespace {

/// Navigation-grade sensor noise: the filter's model of the sensor profile
/// (the one definition, sensors/imu_error_model.cpp).
SensorNoise navigation_grade_noise() {
  return filter_sensor_noise(filter_imu_model("navigation-grade"));
}

/// In-motion alignment options with the navigation-grade noise (σ floors).
MotionAlignmentOptions navigation_grade_options() {
  MotionAlignmentOptions o;
  o.noise = navigation_grade_noise();
  return o;
}

/// Exact increments of an IMU at rest at an attitude: f_b = C_n^b (0,0,−g),
/// ω_b = C_n^b ω_ie^n; optional sensor errors.
std::vector<ImuSample> static_imu(double roll, double pitch, double yaw, double lat,
                                  double duration_s, double rate_hz, const SensorNoise* noise = nullptr,
                                  const Vector3d& ba = Vector3d::Zero(),
                                  const Vector3d& bg = Vector3d::Zero(), unsigned seed = 1,
                                  double t0 = 100.0) {
  const Eigen::Matrix3d c_nb = earth::euler_to_quaternion(roll, pitch, yaw).toRotationMatrix().transpose();
  const double g = earth::normal_gravity_ned(lat, 0.0).norm();
  const Vector3d f = c_nb * Vector3d(0.0, 0.0, -g);
  const Vector3d w = c_nb * earth::earth_rate_ned(lat);
  const double dt = 1.0 / rate_hz;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<ImuSample> out;
  const int n = static_cast<int>(std::lround(duration_s * rate_hz));
  for (int k = 1; k <= n; ++k) {
    ImuSample s;
    s.time_s = t0 + k * dt;
    s.dv_mps = (f + ba) * dt;
    s.dtheta_rad = (w + bg) * dt;
    if (noise != nullptr) {
      s.dv_mps += Vector3d(n01(rng), n01(rng), n01(rng)) * noise->vrw_mps_per_sqrts * std::sqrt(dt);
      s.dtheta_rad += Vector3d(n01(rng), n01(rng), n01(rng)) * noise->arw_rad_per_sqrts * std::sqrt(dt);
    }
    out.push_back(s);
  }
  return out;
}

double angle_diff(double a, double b) { return std::remainder(a - b, 2.0 * M_PI); }

}  // namespace

// Noise-free static data at several attitudes and latitudes: roll and pitch
// within 1e-6 rad, heading within 1e-4 rad.
TEST(Alignment, StaticNoiseFreeLevellingAndGyrocompassing) {
  const double attitudes[][3] = {{0.0, 0.0, 0.0},       {2.0, -1.5, 37.0},  {-5.0, 3.0, 135.0},
                                 {1.0, 4.0, -100.0},    {-0.5, -0.2, 179.0}, {10.0, -8.0, -45.0}};
  for (double lat_deg : {0.0, 35.0, 50.0, 70.0, -42.0}) {
    for (const auto& a : attitudes) {
      const double lat = lat_deg * kDeg_rad;
      const auto imu = static_imu(a[0] * kDeg_rad, a[1] * kDeg_rad, a[2] * kDeg_rad, lat, 60.0, 300.0);
      const StaticAlignment al = align_static(imu, lat);
      EXPECT_LT(std::abs(al.roll_rad - a[0] * kDeg_rad), 1e-6) << lat_deg << " " << a[2];
      EXPECT_LT(std::abs(al.pitch_rad - a[1] * kDeg_rad), 1e-6) << lat_deg << " " << a[2];
      EXPECT_LT(std::abs(angle_diff(al.yaw_rad, a[2] * kDeg_rad)), 1e-4) << lat_deg << " " << a[2];
      const Eigen::Quaterniond q = earth::euler_to_quaternion(a[0] * kDeg_rad, a[1] * kDeg_rad, a[2] * kDeg_rad);
      EXPECT_LT(q.angularDistance(al.q_nb), 1e-4);
      EXPECT_NEAR(al.t1_s - al.t0_s, 60.0, 1e-9);
    }
  }
}

// Navigation-grade noise and biases: errors within 3σ of the reported σ,
// and the σ at the expected level (tilt ≈ σ_ba/g, heading ≈ σ_bω/(Ω cosL)).
TEST(Alignment, StaticWithNavigationGradeErrorsWithinSigma) {
  const SensorNoise noise = navigation_grade_noise();
  const double lat = 50.0 * kDeg_rad;
  const Vector3d ba = Vector3d(0.7, -1.0, 0.5) * noise.accel_bias.sigma;
  const Vector3d bg = Vector3d(-0.8, 1.0, 0.3) * noise.gyro_bias.sigma;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const auto imu = static_imu(1.5 * kDeg_rad, -2.0 * kDeg_rad, 63.0 * kDeg_rad, lat, 600.0, 200.0, &noise, ba,
                                bg, seed);
    const StaticAlignment al = align_static(imu, lat, 0.0, noise);
    EXPECT_LT(std::abs(al.roll_rad - 1.5 * kDeg_rad), 3.0 * al.sigma_rpy_rad.x());
    EXPECT_LT(std::abs(al.pitch_rad + 2.0 * kDeg_rad), 3.0 * al.sigma_rpy_rad.y());
    EXPECT_LT(std::abs(angle_diff(al.yaw_rad, 63.0 * kDeg_rad)), 3.0 * al.sigma_rpy_rad.z());
    EXPECT_NEAR(al.sigma_rpy_rad.x(), noise.accel_bias.sigma / 9.81, 0.2 * noise.accel_bias.sigma / 9.81);
    const double expect_yaw =
        std::hypot(noise.gyro_bias.sigma, noise.arw_rad_per_sqrts / std::sqrt(600.0)) /
        (earth::kOmegaIe_radps * std::cos(lat));
    EXPECT_NEAR(al.sigma_rpy_rad.z(), expect_yaw, 0.2 * expect_yaw);
    EXPECT_EQ(al.sigma_ned_rad, al.sigma_rpy_rad);
  }
}

// Data that are not static, or not in m/s², are refused.
TEST(Alignment, StaticRefusesBadData) {
  const double lat = 50.0 * kDeg_rad;
  auto imu = static_imu(0.0, 0.0, 0.0, lat, 10.0, 100.0);
  std::vector<ImuSample> in_g = imu;
  for (auto& s : in_g) s.dv_mps /= 9.81;  // specific force in g
  EXPECT_THROW((void)align_static(in_g, lat), std::invalid_argument);
  std::vector<ImuSample> turning = imu;
  for (auto& s : turning) s.dtheta_rad.z() += 0.01 * 0.01;  // 0.01 rad/s
  EXPECT_THROW((void)align_static(turning, lat), std::invalid_argument);
  EXPECT_THROW((void)align_static(std::span<const ImuSample>(imu.data(), 1), lat),
               std::invalid_argument);
  std::vector<ImuSample> back = imu;
  back[5].time_s = back[4].time_s;
  EXPECT_THROW((void)align_static(back, lat), std::invalid_argument);
  std::vector<ImuSample> nan = imu;
  nan[3].dv_mps.y() = std::nan("");
  EXPECT_THROW((void)align_static(nan, lat), std::invalid_argument);
}

// IMU-only detection finds the two parked periods around a taxi with
// vibration and turns; GNSS confirms only the one where the speed is zero
// (the second "static" segment is uniform motion, invisible to an IMU).
TEST(Alignment, StaticPeriodDetection) {
  const double lat = 48.0 * kDeg_rad;
  const SensorNoise noise = navigation_grade_noise();
  const double rate = 200.0;
  auto a = static_imu(0.5 * kDeg_rad, 1.0 * kDeg_rad, 20.0 * kDeg_rad, lat, 120.0, rate, &noise, Vector3d::Zero(),
                      Vector3d::Zero(), 1, 0.0);
  // Taxi: vibration 0.5 m/s² and yaw motion 0.05 rad/s for 60 s.
  std::mt19937 rng(9);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<ImuSample> imu = a;
  double t = imu.back().time_s;
  for (int k = 1; k <= static_cast<int>(60 * rate); ++k) {
    ImuSample s;
    s.time_s = t + k / rate;
    s.dv_mps = Vector3d(0.5 * n01(rng), 0.5 * n01(rng), -9.81 + 0.5 * n01(rng)) / rate;
    s.dtheta_rad = Vector3d(0.0, 0.0, 0.05 * std::sin(s.time_s)) / rate;
    imu.push_back(s);
  }
  t = imu.back().time_s;
  auto b = static_imu(0.0, 0.0, 90.0 * kDeg_rad, lat, 90.0, rate, &noise, Vector3d::Zero(),
                      Vector3d::Zero(), 2, t);
  imu.insert(imu.end(), b.begin(), b.end());

  const auto periods = find_static_periods(imu);
  ASSERT_EQ(periods.size(), 2u);
  EXPECT_NEAR(periods[0].t0_s, 0.005, 1.1);
  EXPECT_NEAR(periods[0].t1_s, 120.0, 1.1);
  EXPECT_NEAR(periods[1].t0_s, 180.0, 1.1);
  EXPECT_NEAR(periods[1].t1_s, 270.0, 1.1);

  std::vector<GnssFix> gnss;
  for (int s = 0; s <= 270; ++s) {
    GnssFix f;
    f.time_s = s;
    f.lat_rad = lat;
    f.vel_ned_mps = s <= 125 ? Vector3d(0.01, -0.02, 0.0) : Vector3d(20.0, 0.0, 0.0);
    gnss.push_back(f);
  }
  const auto confirmed = find_static_periods(imu, gnss);
  ASSERT_EQ(confirmed.size(), 1u);
  EXPECT_NEAR(confirmed[0].t0_s, 0.0, 1.1);
  EXPECT_NEAR(confirmed[0].t1_s, 120.0, 1.1);
  // The streaming detector gives the same as the batch call.
  StaticDetector d;
  for (const auto& s : imu) d.add(s);
  const auto streamed = d.finish();
  ASSERT_EQ(streamed.size(), periods.size());
  EXPECT_EQ(streamed[1].t1_s, periods[1].t1_s);
  // A gap breaks a period.
  std::vector<ImuSample> gap(a.begin(), a.end());
  for (std::size_t i = gap.size() / 2; i < gap.size(); ++i) gap[i].time_s += 2.0;
  const auto split = find_static_periods(gap);
  ASSERT_EQ(split.size(), 2u);
}

namespace {

/// A 60 s flight segment from commanded rates (forward mechanization gives
/// the truth): level flight at 80 m/s, a flat turn, a speed change; IMU at
/// 100 Hz on whole-second-aligned epochs, GNSS velocity at 1 Hz (antenna).
struct MotionData {
  std::vector<ImuSample> imu;
  std::vector<GnssFix> gnss;
  std::vector<NavState> truth_at_fix;
};

MotionData motion(bool manoeuvre, const Vector3d& lever, bool noisy = false, unsigned seed = 1) {
  const SensorNoise noise = navigation_grade_noise();
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const Vector3d ba = Vector3d(0.6, -0.9, 0.4) * noise.accel_bias.sigma;
  const Vector3d bg = Vector3d(0.5, 1.0, -0.7) * noise.gyro_bias.sigma;
  const NormalGravityModel gravity;
  NavState s;
  s.time_s = 500.0;
  s.lat_rad = 45.0 * kDeg_rad;
  s.lon_rad = 7.0 * kDeg_rad;
  s.h_m = 2000.0;
  const double yaw0 = 30.0 * kDeg_rad;
  s.q_nb = earth::euler_to_quaternion(0.01, 0.04, yaw0);
  s.vel_ned_mps = 80.0 * Vector3d(std::cos(yaw0), std::sin(yaw0), 0.0);
  MotionData m;
  const double dt = 0.01;
  ImuSample prev;
  auto add_fix = [&](const NavState& at, const Vector3d& omega) {
    GnssFix f;
    f.time_s = at.time_s;
    f.lat_rad = at.lat_rad;
    f.lon_rad = at.lon_rad;
    f.h_m = at.h_m;
    f.vel_ned_mps = antenna_velocity(at, omega, lever);
    if (noisy) f.vel_ned_mps += Vector3d(n01(rng), n01(rng), n01(rng)) * 0.01;
    m.gnss.push_back(f);
    m.truth_at_fix.push_back(at);
  };
  Vector3d omega = Vector3d::Zero();
  add_fix(s, omega);
  for (int k = 1; k <= 6000; ++k) {
    const double tau = (k - 0.5) * dt;
    const Eigen::Matrix3d c_bn = s.q_nb.toRotationMatrix();
    const Vector3d w_ie = earth::earth_rate_ned(s.lat_rad);
    const Vector3d w_en = earth::transport_rate_ned(s.lat_rad, s.h_m, s.vel_ned_mps);
    const double r = manoeuvre && tau > 10.0 && tau < 40.0 ? 0.03 : 0.0;
    const double acc = manoeuvre && tau > 42.0 && tau < 52.0 ? 0.8 : 0.0;
    const Vector3d u = s.vel_ned_mps.normalized();
    const Vector3d perp(-u.y(), u.x(), 0.0);
    const Vector3d a_n = acc * u + s.vel_ned_mps.norm() * r * perp;
    const Vector3d f_n = a_n - gravity.gravity_ned(s.lat_rad, s.lon_rad, s.h_m) +
                         (2.0 * w_ie + w_en).cross(s.vel_ned_mps);
    omega = c_bn.transpose() * (w_ie + w_en) + c_bn.transpose() * Vector3d(0.0, 0.0, r);
    ImuSample cur;
    cur.time_s = 500.0 + k * dt;
    cur.dv_mps = c_bn.transpose() * f_n * dt;
    cur.dtheta_rad = omega * dt;
    s = mechanize(s, k == 1 ? cur : prev, cur, gravity);
    prev = cur;
    if (noisy) {
      cur.dv_mps += ba * dt + Vector3d(n01(rng), n01(rng), n01(rng)) * noise.vrw_mps_per_sqrts * std::sqrt(dt);
      cur.dtheta_rad += bg * dt + Vector3d(n01(rng), n01(rng), n01(rng)) * noise.arw_rad_per_sqrts * std::sqrt(dt);
    }
    m.imu.push_back(cur);
    if (k % 100 == 0) add_fix(s, omega);
  }
  return m;
}

}  // namespace

// With a turn and a speed change in the window the Wahba solution finds the
// full attitude (including a lever arm); without excitation it keeps the
// tilt and falls back to the GNSS track heading.
TEST(Alignment, InMotionWahbaAndTrackFallback) {
  const Vector3d lever(1.0, 0.3, -1.2);
  const MotionData m = motion(true, lever);
  MotionAlignmentOptions opt = navigation_grade_options();
  opt.lever_arm_b_m = lever;
  const MotionAlignment al = align_in_motion(m.imu, m.gnss, opt);
  EXPECT_EQ(al.heading, HeadingSource::kWahba);
  EXPECT_EQ(al.epochs, 61);
  EXPECT_DOUBLE_EQ(al.time_s, m.gnss.back().time_s);
  const Eigen::Quaterniond& q_true = m.truth_at_fix.back().q_nb;
  const Vector3d e_true = earth::quaternion_to_euler(q_true);
  RecordProperty("wahba_attitude_error_rad", std::to_string(q_true.angularDistance(al.q_nb)));
  EXPECT_LT(q_true.angularDistance(al.q_nb), 2e-4);
  EXPECT_LT(std::abs(angle_diff(al.yaw_rad, e_true.z())), 2e-4);
  EXPECT_LT(al.sigma_ned_rad.z(), opt.max_wahba_heading_sigma_rad);
  EXPECT_GT(al.sigma_ned_rad.minCoeff(), 0.0);

  const MotionData straight = motion(false, Vector3d::Zero());
  const MotionAlignment st = align_in_motion(straight.imu, straight.gnss, navigation_grade_options());
  EXPECT_EQ(st.heading, HeadingSource::kGnssTrack);
  const Vector3d e_st = earth::quaternion_to_euler(straight.truth_at_fix.back().q_nb);
  EXPECT_LT(std::abs(st.roll_rad - e_st.x()), 2e-4);
  EXPECT_LT(std::abs(st.pitch_rad - e_st.y()), 2e-4);
  EXPECT_LT(std::abs(angle_diff(st.yaw_rad, e_st.z())), 1e-3);  // track = heading here
  EXPECT_EQ(st.sigma_ned_rad.z(), MotionAlignmentOptions{}.track_heading_sigma_rad);

  // The one-fix track method.
  const MotionAlignment one = align_in_motion(straight.gnss.back());
  EXPECT_LT(std::abs(angle_diff(one.yaw_rad, e_st.z())), 1e-3);
  EXPECT_EQ(one.roll_rad, 0.0);
  GnssFix slow = straight.gnss.back();
  slow.vel_ned_mps = Vector3d(1.0, 0.5, 0.0);
  EXPECT_THROW((void)align_in_motion(slow), std::invalid_argument);
  EXPECT_THROW((void)align_in_motion(m.imu, std::span<const GnssFix>(m.gnss.data(), 2)),
               std::invalid_argument);
}

// Navigation-grade IMU errors and 1 cm/s GNSS velocity noise: the Wahba
// attitude error stays within 3σ of the reported σ on every axis.
TEST(Alignment, InMotionWahbaWithNoiseWithinSigma) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const MotionData m = motion(true, Vector3d::Zero(), true, seed);
    const MotionAlignment al = align_in_motion(m.imu, m.gnss, navigation_grade_options());
    ASSERT_EQ(al.heading, HeadingSource::kWahba);
    // ψ: the rotation vector of Ĉ Cᵀ, NED.
    const Vector3d psi = earth::quaternion_to_rotation_vector(al.q_nb * m.truth_at_fix.back().q_nb.conjugate());
    for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(psi(i)), 3.0 * al.sigma_ned_rad(i)) << seed << " " << i;
    EXPECT_LT(al.sigma_ned_rad.z(), 2e-3);
    EXPECT_GT(al.rms_residual_mps, 0.005);
  }
}
