// Sample-based calibration: multilinear grid, deflection adjustment
// (acceptance: a 10″ deflection within 1″), TRP table against the true
// pose- and temperature-dependent errors, linear exactness of regrid and
// smoothing, S spaces, clamping policy, document round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "engine/calibration/calibration.hpp"
#include "engine/calibration/deflection_estimate.hpp"
#include "engine/calibration/lookup_table.hpp"
#include "engine/calibration/lut_build.hpp"
#include "engine/calibration/lut_grid.hpp"
#include "engine/calibration/pose_average.hpp"
#include "engine/core/units.hpp"
#include "engine/earth/earth.hpp"
#include "engine/sensors/imu_error_generator.hpp"
#include "engine/simulation/lab_scenario.hpp"
#include "engine/simulation/lab_simulation.hpp"

using namespace strapgrav;

namespace {


std::vector<PoseAverage> run_holds(const LabScenario& s) {
  const LabSimulation sim(s);
  const StaticIntervalDetector det = run_static_detector(sim);
  return average_holds(det, sim.holds(), 1.0);
}

/// A TRP lab: level poses + roll × pitch grid at five temperatures.
LabScenario trp_lab() {
  LabScenario s;
  s.rate_hz = 10.0;
  s.seed = 3;
  s.site.xi_arcsec = 8.0;
  s.site.eta_arcsec = -4.0;
  s.oven.temperatures_c = {10.0, 17.5, 25.0, 32.5, 40.0};
  s.oven.settle_s = 1800.0;
  s.oven.sensor_lag_s = 300.0;
  s.poses.sets = {"level", "grid"};
  s.poses.grid_roll_deg = {-30, -15, 0, 15, 30};
  s.poses.grid_pitch_deg = {-10, 0, 10};
  s.poses.hold_s = 30.0;
  s.imu = imu_profile("navigation-grade");
  TriadErrorSpec& a = s.imu.accel;
  a.bias_instability.setZero();
  a.scale_negative_ppm = Eigen::Vector3d(60.0, -45.0, 90.0);
  a.scale_vs_temp_ppm[2].coeffs = {-0.3, 0.01};
  a.bias_vs_temp[2].coeffs = {1.5 * kMicroG_mps2, 0.02 * kMicroG_mps2, -0.002 * kMicroG_mps2};  // cubic
  s.imu.gyro.bias_instability.setZero();
  const double q = kMicroG_mps2 / (kG0_mps2 * kG0_mps2);  // 1 µg/g²
  s.lab_errors.quadratic_per_mps2[2] = {0, 0, 40 * q, 0, 25 * q, -15 * q};
  s.lab_errors.quadratic_per_mps2[0] = {10 * q, 0, 0, 0, 30 * q, 0};
  return s;
}

LutOptions trp_options(const LabScenario& s) {
  LutOptions o;
  o.space = SampleSpace::TRP;
  o.t.step = 7.5;
  o.r.step = 15.0 * kDeg_rad;
  o.p.step = 10.0 * kDeg_rad;
  o.t.smooth_sigma = o.r.smooth_sigma = o.p.smooth_sigma = 0.0;
  o.gravity_mps2 = s.gravity_mps2();
  o.latitude_rad = s.site.lat_deg * kDeg_rad;
  return o;
}

/// The noise-free accelerometer error (measured − true) of the scenario's
/// sensor at temperature T and attitude (roll, pitch), m/s².
Eigen::Vector3d true_error(const LabScenario& s, double temp_c, double roll, double pitch) {
  ImuErrorSpec spec = s.imu;
  spec.accel.white_noise.setZero();
  spec.gyro.white_noise.setZero();
  ImuErrorGenerator gen(spec, 1.0, 1);
  const LabSimulation sim(s);
  const Eigen::Matrix3d c_bn = earth::euler_to_quaternion(roll, pitch, 0.0).toRotationMatrix().transpose();
  ImuSample truth;
  truth.dv_mps = c_bn * (-sim.gravity_ned_mps2());
  const ImuSample m = gen.apply(truth, temp_c);
  return m.dv_mps + s.lab_errors.accel_error_mps2(truth.dv_mps) - truth.dv_mps;
}

}  // namespace

TEST(CalibrationLut, GridIsExactForMultilinearFunctions) {
  RegularGrid g({{'T', -5.0, 2.5, 9}, {'R', -0.5, 0.25, 5}, {'P', -0.2, 0.1, 5}}, 2);
  auto f = [](double t, double r, double p) { return 1.0 + 0.3 * t - 2.0 * r + 4.0 * p + 0.7 * t * r - 0.4 * r * p * t; };
  for (std::size_t n = 0; n < g.nodes(); ++n) {
    const double t = g.coordinate(n, 0), r = g.coordinate(n, 1), p = g.coordinate(n, 2);
    g.values[2 * n] = f(t, r, p);
    g.values[2 * n + 1] = -f(t, r, p);
  }
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ut(-5.0, 15.0), ur(-0.5, 0.5), up(-0.2, 0.2);
  for (int i = 0; i < 200; ++i) {
    const double x[3] = {ut(rng), ur(rng), up(rng)};
    double out[2];
    EXPECT_EQ(g.interpolate(x, out), 0u);
    EXPECT_NEAR(out[0], f(x[0], x[1], x[2]), 1e-12);
    EXPECT_NEAR(out[1], -out[0], 1e-15);
  }
  // Outside: clamped to the edge and flagged per axis.
  const double x[3] = {20.0, 0.1, -0.3};
  double out[2];
  EXPECT_EQ(g.interpolate(x, out), (1u << 0) | (1u << 2));
  EXPECT_NEAR(out[0], f(15.0, 0.1, -0.2), 1e-12);
}

TEST(CalibrationLut, DeflectionOfTheVerticalWithinOneArcsecond) {
  // Acceptance: a simulated 10″ deflection (and −6″ east-west) is recovered
  // within 1″ from the horizontal poses, with the full navigation-grade
  // sensor (including bias instability) at three temperatures.
  LabScenario s;
  s.rate_hz = 10.0;
  s.seed = 17;
  s.site.xi_arcsec = 10.0;
  s.site.eta_arcsec = -6.0;
  s.table.azimuth_deg = 30.0;
  s.oven.temperatures_c = {10.0, 25.0, 40.0};
  s.oven.settle_s = 600.0;
  s.oven.sensor_lag_s = 100.0;
  s.poses.sets = {"level"};
  s.poses.hold_s = 60.0;
  s.imu = imu_profile("navigation-grade");
  const auto poses = run_holds(s);
  const DeflectionEstimate d = estimate_deflection(poses, s.gravity_mps2());
  EXPECT_EQ(d.level_poses, 12);
  EXPECT_EQ(d.groups, 3);
  RecordProperty("xi_error_arcsec", std::to_string(d.xi_rad / kArcsec_rad - 10.0));
  RecordProperty("eta_error_arcsec", std::to_string(d.eta_rad / kArcsec_rad + 6.0));
  RecordProperty("sigma_xi_arcsec", std::to_string(d.sigma_xi_rad / kArcsec_rad));
  EXPECT_NEAR(d.xi_rad / kArcsec_rad, 10.0, 1.0);
  EXPECT_NEAR(d.eta_rad / kArcsec_rad, -6.0, 1.0);
  EXPECT_LT(d.sigma_xi_rad / kArcsec_rad, 0.5);
  // Upright poses alone cannot separate the deflection from the biases.
  std::vector<PoseAverage> upright;
  for (const PoseAverage& p : poses)
    if (p.hold.pose.label == "upright") upright.push_back(p);
  EXPECT_THROW((void)estimate_deflection(upright, s.gravity_mps2()), InputError);
}

TEST(CalibrationLut, TrpTableFollowsPoseAndTemperatureDependentErrors) {
  const LabScenario s = trp_lab();
  const auto poses = run_holds(s);
  const LookupTable t = build_lut(poses, trp_options(s));
  EXPECT_NEAR(t.deflection.xi_rad / kArcsec_rad, 8.0, 1.0);
  EXPECT_NEAR(t.deflection.eta_rad / kArcsec_rad, -4.0, 1.0);
  ASSERT_EQ(t.accel.size(), 1u);
  EXPECT_EQ(t.accel[0].axes()[0].count, 5);
  EXPECT_EQ(t.accel[0].axes()[1].count, 5);
  EXPECT_EQ(t.accel[0].axes()[2].count, 3);
  EXPECT_EQ(t.samples, 75);
  // At the nodes: the table reproduces the true error to the noise level
  // (30-s holds: σ 0.7 µg per axis, the worst of 225 values ≈ 3σ); between
  // the nodes (mid temperature, mid angles) multilinear interpolation of
  // the smooth errors adds < 1 µg (the cubic thermal bias over 7.5 °C).
  double worst_node = 0.0, worst_mid = 0.0, raw = 0.0;
  for (double temp : {10.0, 13.75, 25.0, 28.75, 36.25, 40.0})
    for (double roll : {-30.0, -22.5, -7.5, 0.0, 15.0, 22.5})
      for (double pitch : {-10.0, -5.0, 0.0, 5.0, 10.0}) {
        const double sensor_t = temp;  // the settled sensor temperature
        Eigen::Vector3d e;
        EXPECT_EQ(t.accel_error(sensor_t, roll * kDeg_rad, pitch * kDeg_rad, Eigen::Vector3d::Zero(), e) &
                      ~static_cast<unsigned>(kCorrectionTemperatureClamped),
                  0u);
        const Eigen::Vector3d tr = true_error(s, sensor_t, roll * kDeg_rad, pitch * kDeg_rad);
        const double err = (e - tr).cwiseAbs().maxCoeff() / kMicroG_mps2;
        const bool node = std::fmod(std::abs(roll), 15.0) == 0.0 && std::fmod(std::abs(pitch), 10.0) == 0.0 &&
                          std::fmod(temp - 10.0, 7.5) == 0.0;
        (node ? worst_node : worst_mid) = std::max(node ? worst_node : worst_mid, err);
        raw = std::max(raw, tr.cwiseAbs().maxCoeff() / kMicroG_mps2);
      }
  RecordProperty("worst_node_error_ug", std::to_string(worst_node));
  RecordProperty("worst_between_nodes_error_ug", std::to_string(worst_mid));
  RecordProperty("largest_uncorrected_error_ug", std::to_string(raw));
  EXPECT_LT(worst_node, 3.0);
  EXPECT_LT(worst_mid, 3.5);
  EXPECT_GT(raw, 100.0);
  EXPECT_LT(t.fit_rms_mps2.maxCoeff() / kMicroG_mps2, 1.5);
}

TEST(CalibrationLut, RegridAndSmoothingKeepLinearTrends) {
  // Synthetic averages whose error is linear in T, R and P (and an exact
  // specific force): the table reproduces it everywhere, edges included,
  // whatever the smoothing.
  LabScenario s = trp_lab();
  s.site.xi_arcsec = s.site.eta_arcsec = 0.0;
  const LabSimulation sim(s);
  auto lin = [](double temp, double roll, double pitch) {
    return Eigen::Vector3d(2e-5 + 1e-6 * temp, -3e-5 + 4e-5 * roll, 1e-4 - 2e-6 * temp + 5e-5 * pitch - 3e-5 * roll);
  };
  std::vector<PoseAverage> poses;
  for (const LabHold& h : sim.holds()) {
    if (h.pose.set == "settle") continue;
    PoseAverage p;
    p.hold = h;
    p.avg.samples = 300;
    p.avg.t_start_s = h.t_start_s;
    p.avg.t_end_s = h.t_end_s;
    // Scattered sensor temperatures on the grid poses; the level poses of a
    // group share one temperature and one error (a bias for the deflection
    // adjustment, the linear error at R = P = 0 for the table).
    const bool level = h.pose.set == "level";
    p.avg.temp_mean_c = p.avg.temp_min_c = p.avg.temp_max_c = h.oven_c + (level ? 0.0 : 0.3 * std::sin(h.index));
    p.avg.f_std_mps2.setConstant(4e-5);
    p.avg.f_mps2 = h.f_true_mps2 + (level ? lin(h.oven_c, 0.0, 0.0) : lin(p.avg.temp_mean_c, h.euler_rad[0], h.euler_rad[1]));
    poses.push_back(p);
  }
  for (double sigma_scale : {0.0, 1.0, 2.0}) {
    LutOptions o = trp_options(s);
    o.t.smooth_sigma = sigma_scale * 10.0;
    o.r.smooth_sigma = sigma_scale * 15.0 * kDeg_rad;
    o.p.smooth_sigma = sigma_scale * 10.0 * kDeg_rad;
    const LookupTable t = build_lut(poses, o);
    EXPECT_NEAR(t.deflection.xi_rad / kArcsec_rad, 0.0, 1e-6);
    double worst = 0.0;
    for (double temp : {10.0, 12.0, 25.0, 38.0, 40.0})
      for (double roll : {-30.0, -29.0, 0.0, 20.0, 30.0})
        for (double pitch : {-10.0, -3.0, 10.0}) {
          Eigen::Vector3d e;
          (void)t.accel_error(temp, roll * kDeg_rad, pitch * kDeg_rad, Eigen::Vector3d::Zero(), e);
          worst = std::max(worst, (e - lin(temp, roll * kDeg_rad, pitch * kDeg_rad)).cwiseAbs().maxCoeff());
        }
    EXPECT_LT(worst / kMicroG_mps2, 1e-3) << "smoothing ×" << sigma_scale;
  }
}

TEST(CalibrationLut, ReadingSpacesAndClampingPolicy) {
  const LabScenario s = trp_lab();
  const auto poses = run_holds(s);
  LutOptions o = trp_options(s);
  o.space = SampleSpace::TS;
  o.s.step = 0.05 * kG0_mps2;
  o.gyro = true;
  const LookupTable t = build_lut(poses, o);
  ASSERT_EQ(t.accel.size(), 3u);  // one (T, S) grid per accelerometer
  ASSERT_EQ(t.gyro.size(), 1u);   // gyros over T only
  EXPECT_EQ(t.gyro[0].axes().size(), 1u);
  // z reads −g cos R cos P ∈ [−g, −0.85 g]: the level reading is inside,
  // an inverted one is clamped and flagged.
  Eigen::Vector3d e;
  EXPECT_EQ(t.accel_error(25.0, 0.0, 0.0, Eigen::Vector3d(0, 0, -9.81), e), 0u);
  EXPECT_NE(t.accel_error(25.0, 0.0, 0.0, Eigen::Vector3d(0, 0, 9.81), e) & kCorrectionReadingClamped, 0u);
  EXPECT_NE(t.accel_error(kNaN, 0.0, 0.0, Eigen::Vector3d(0, 0, -9.81), e) & kCorrectionNoTemperature, 0u);
  EXPECT_NE(t.accel_error(60.0, 0.0, 0.0, Eigen::Vector3d(0, 0, -9.81), e) & kCorrectionTemperatureClamped, 0u);
  // Document round trip of an S space and of TRP; apply() == the table.
  for (SampleSpace space : {SampleSpace::TS, SampleSpace::TRP, SampleSpace::T, SampleSpace::TPS}) {
    o.space = space;
    CalibrationDocument d;
    d.method = CalibrationMethod::Lut;
    d.lut = build_lut(poses, o);
    const CalibrationDocument back = calibration_from_json(nlohmann::json::parse(to_json(d).dump()));
    ASSERT_TRUE(back.lut.has_value());
    ImuSample a;
    a.dv_mps = Eigen::Vector3d(0.1, -0.2, -0.98);
    a.dtheta_rad = Eigen::Vector3d(1e-6, 2e-6, -3e-6);
    a.temp_c = 31.0;
    ImuSample b = a;
    const unsigned fa = d.lut->correct(a, 10 * kDeg_rad, -4 * kDeg_rad, 0.1);
    const unsigned fb = apply(back, b, 10 * kDeg_rad, -4 * kDeg_rad, 0.1);
    EXPECT_EQ(fa, fb) << to_string(space);
    EXPECT_LT((a.dv_mps - b.dv_mps).norm(), 1e-15) << to_string(space);
    EXPECT_LT((a.dtheta_rad - b.dtheta_rad).norm(), 1e-18) << to_string(space);
    EXPECT_NE(a.dv_mps, Eigen::Vector3d(0.1, -0.2, -0.98));
  }
  // Outside the attitude range of a TRP table: clamped and flagged.
  o.space = SampleSpace::TRP;
  const LookupTable trp = build_lut(poses, o);
  EXPECT_NE(trp.accel_error(25.0, 60 * kDeg_rad, 0.0, Eigen::Vector3d::Zero(), e) & kCorrectionAttitudeClamped, 0u);
}

TEST(CalibrationLut, RefusesWithoutLevelPoses) {
  LabScenario s = trp_lab();
  s.poses.sets = {"grid"};
  s.oven.temperatures_c = {25.0};
  const auto poses = run_holds(s);
  try {
    (void)build_lut(poses, trp_options(s));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("level"), std::string::npos) << e.what();
  }
  LutOptions o = trp_options(s);
  o.estimate_deflection = false;
  const LookupTable t = build_lut(poses, o);
  EXPECT_FALSE(t.deflection.estimated);
}

// The temperature layers (LutThermalLayers): one per oven set point, at its
// holds' mean temperature and time, and weights that are the table's
// response to each layer: shifting the z errors of every hold of layer j by
// δ_j moves the level z value at node n by exactly Σ_j w_nj δ_j (the table
// is linear in its samples), with the local-quadratic temperature smoothing
// mixing neighbouring layers. Round trip through the document; a row that
// does not sum to 1 is refused naming the field.
TEST(CalibrationLut, TemperatureLayersAreTheWeightsOfTheSetPointsInTheTable) {
  const LabScenario s = trp_lab();
  const auto poses = run_holds(s);
  LutOptions o = trp_options(s);
  o.t.step = 2.5;
  o.t.smooth_sigma = 8.0;
  o.estimate_deflection = false;
  const LookupTable t = build_lut(poses, o);
  const LutThermalLayers& l = t.layers;
  ASSERT_EQ(l.temp_c.size(), 5u);
  ASSERT_EQ(l.node_temp_c.size(), 13u);
  ASSERT_EQ(l.level_z_weights.rows(), 13);
  for (std::size_t j = 0; j < 5; ++j) {
    EXPECT_NEAR(l.temp_c[j], s.oven.temperatures_c[j], 0.5);
    if (j > 0) {
      EXPECT_GT(l.time_s[j], l.time_s[j - 1] + 1800.0);
    }
    // The fit RMS over √(holds within a step of level): the 3 × 3 grid
    // poses about level and the level poses, the same count at every set point.
    const double holds = std::pow(t.fit_rms_mps2.z() / l.white_sigma_mps2[j], 2);
    EXPECT_NEAR(holds, std::round(holds), 1e-9);
    EXPECT_GE(holds, 9.0);
    EXPECT_DOUBLE_EQ(l.white_sigma_mps2[j], l.white_sigma_mps2[0]);
  }
  for (Eigen::Index n = 0; n < 13; ++n) EXPECT_NEAR(l.level_z_weights.row(n).sum(), 1.0, 1e-9);
  EXPECT_GT(l.level_z_weights(6, 1), 0.05);  // the smoothing mixes the layers
  const std::vector<double> shift_ug = {0.7, -1.3, 2.1, 0.4, -0.9};
  std::vector<PoseAverage> shifted = poses;
  for (PoseAverage& p : shifted)
    p.avg.f_mps2.z() += shift_ug[static_cast<std::size_t>(p.hold.temp_index)] * kMicroG_mps2;
  const LookupTable u = build_lut(shifted, o);
  for (Eigen::Index n = 0; n < 13; ++n) {
    Eigen::Vector3d a, b;
    (void)t.accel_error(l.node_temp_c[static_cast<std::size_t>(n)], 0.0, 0.0, Eigen::Vector3d::Zero(), a);
    (void)u.accel_error(l.node_temp_c[static_cast<std::size_t>(n)], 0.0, 0.0, Eigen::Vector3d::Zero(), b);
    double expect = 0.0;
    for (Eigen::Index j = 0; j < 5; ++j) expect += l.level_z_weights(n, j) * shift_ug[static_cast<std::size_t>(j)];
    EXPECT_NEAR((b.z() - a.z()) / kMicroG_mps2, expect, 1e-9) << "node " << n;
  }
  // Between the nodes the weights interpolate as the table does.
  const Eigen::VectorXd mid = l.weights_at(0.5 * (l.node_temp_c[3] + l.node_temp_c[4]));
  EXPECT_NEAR((mid - 0.5 * (l.level_z_weights.row(3) + l.level_z_weights.row(4)).transpose()).norm(), 0.0, 1e-15);
  EXPECT_EQ(l.weights_at(99.0), l.level_z_weights.row(12).transpose());
  // The document keeps them; a broken row is refused by name.
  CalibrationDocument d;
  d.method = CalibrationMethod::Lut;
  d.lut = t;
  nlohmann::json j = to_json(d);
  const CalibrationDocument back = calibration_from_json(nlohmann::json::parse(j.dump()));
  ASSERT_TRUE(back.lut.has_value());
  EXPECT_EQ(back.lut->layers.time_s, l.time_s);
  EXPECT_NEAR((back.lut->layers.level_z_weights - l.level_z_weights).cwiseAbs().maxCoeff(), 0.0, 1e-15);
  nlohmann::json& lut = j["lut"];
  ASSERT_TRUE(lut.contains("temperature_layers"));
  lut["temperature_layers"]["level_z_weights"][0] = 0.5;
  try {
    (void)calibration_from_json(j);
    FAIL() << "a row summing to other than 1 was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("level_z_weights"), std::string::npos) << e.what();
  }
  // A document without layers (written before them) reads with none.
  lut.erase("temperature_layers");
  EXPECT_TRUE(calibration_from_json(j).lut->layers.empty());
}

namespace {

/// The level z error of a table minus the sensor's true error at T, µg,
/// over 4–48 °C every 2 °C, with its mean removed (a constant cancels in
/// a flight between its parks).
std::vector<double> level_z_deviation_ug(const LookupTable& t, const LabScenario& s) {
  LabScenario quiet = s;
  quiet.imu.accel.bias_instability.setZero();
  std::vector<double> d;
  for (double temp = 4.0; temp <= 48.0; temp += 2.0) {
    Eigen::Vector3d e;
    (void)t.accel_error(temp, 0.0, 0.0, Eigen::Vector3d(0.0, 0.0, -s.gravity_mps2()), e);
    d.push_back((e.z() - true_error(quiet, temp, 0.0, 0.0).z()) / kMicroG_mps2);
  }
  double mean = 0.0;
  for (double x : d) mean += x / static_cast<double>(d.size());
  for (double& x : d) x -= mean;
  return d;
}

double rms(const std::vector<double>& v) {
  double ss = 0.0;
  for (double x : v) ss += x * x;
  return std::sqrt(ss / static_cast<double>(v.size()));
}

/// The table of METHODS.md's 64-h session (tests/data/lab_lut_64h.json) with the given T smoothing.
LookupTable session_table(const LabScenario& s, const std::vector<PoseAverage>& poses, double t_smooth_c) {
  LutOptions o;
  o.gravity_mps2 = s.gravity_mps2();
  o.latitude_rad = s.site.lat_deg * kDeg_rad;
  o.t.smooth_sigma = t_smooth_c;
  return build_lut(poses, o);
}

}  // namespace

// Why the temperature axis is smoothed by default (LutOptions::t): in
// METHODS.md's 64-h session the set points are 3.8 °C and about 4.3 h
// apart, and the navigation-grade wander (τ_c 8 h) puts ±1 µg of wiggle
// along T into an unsmoothed table; the default local-quadratic σ of 6 °C
// averages it, and on the session's cubic sensor without wander it stays
// within half a µg of the unsmoothed table (a local-linear fit of that σ
// bends a cubic by ½·f''·σ²: 1.8 µg over 25 °C).
TEST(CalibrationLut, TemperatureSmoothingAveragesTheLabsWanderAndKeepsACubic) {
  const LabScenario s = read_lab_scenario_file(STRAPGRAV_SOURCE_DIR "/tests/data/lab_lut_64h.json");
  ASSERT_GT(s.imu.accel.bias_instability.z(), 0.0);
  const auto poses = run_holds(s);
  const double raw = rms(level_z_deviation_ug(session_table(s, poses, 0.0), s));
  const double smoothed = rms(level_z_deviation_ug(session_table(s, poses, LutOptions{}.t.smooth_sigma), s));
  std::printf("64-h session, level z table - truth: RMS %.3f ug unsmoothed, %.3f ug at the default\n", raw, smoothed);
  EXPECT_GT(raw, 0.3);
  EXPECT_LT(smoothed, 0.75 * raw);
  LabScenario quiet = s;
  quiet.imu.accel.bias_instability.setZero();
  const auto quiet_poses = run_holds(quiet);
  const std::vector<double> a = level_z_deviation_ug(session_table(quiet, quiet_poses, 0.0), quiet);
  const std::vector<double> b = level_z_deviation_ug(session_table(quiet, quiet_poses, LutOptions{}.t.smooth_sigma), quiet);
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(b[i] - a[i]));
  std::printf("without wander: the default smoothing moves the level z table by at most %.3f ug\n", worst);
  EXPECT_LT(worst, 0.5);
}
