// Thermal calibration: BSC/BSSC per oven temperature and repetition,
// polynomials in temperature with repeatability statistics; the 1-D Z-bias
// approach; the document round trip and the per-sample correction.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/calibration/calibration.hpp"
#include "engine/calibration/thermal_fit.hpp"
#include "engine/core/units.hpp"
#include "engine/simulation/lab_scenario.hpp"
#include "engine/simulation/lab_simulation.hpp"

using namespace strapgrav;

namespace {


/// 3 oven temperatures × 2 repetitions of the 26 poses (30 s holds, 10 Hz);
/// BSC-model errors whose bias and scale change with temperature.
LabScenario thermal_lab(bool asymmetric) {
  LabScenario s;
  s.rate_hz = 10.0;
  s.seed = 5;
  s.oven.temperatures_c = {10.0, 25.0, 40.0};
  s.oven.settle_s = 1800.0;
  s.oven.sensor_lag_s = 300.0;
  s.poses.sets = {"26"};
  s.poses.hold_s = 30.0;
  s.poses.repetitions = 2;
  s.imu = imu_profile("navigation-grade");
  TriadErrorSpec& a = s.imu.accel;
  a.bias_instability.setZero();
  a.misalignment_rad(0, 1) = a.misalignment_rad(0, 2) = a.misalignment_rad(1, 2) = 0.0;
  a.scale_negative_ppm = asymmetric ? Eigen::Vector3d(60.0, -45.0, 90.0) : Eigen::Vector3d::Zero();
  a.scale_vs_temp_ppm[0].coeffs = {0.5};
  a.scale_vs_temp_ppm[2].coeffs = {-0.3, 0.01};
  s.imu.gyro.bias_instability.setZero();
  return s;
}

struct Session {
  LabScenario lab;
  std::vector<StaticAverage> intervals, chunks;
};

Session run(const LabScenario& s) {
  const LabSimulation sim(s);
  const StaticIntervalDetector det = run_static_detector(sim);
  return {s, det.intervals(), det.intervals(60.0)};
}

ThermalOptions options(const LabScenario& s, bool asymmetric) {
  ThermalOptions o;
  o.bsc.asymmetric = asymmetric;
  o.bsc.gravity_mps2 = s.gravity_mps2();
  o.bsc.latitude_rad = s.site.lat_deg * kDeg_rad;
  return o;
}

/// The true accelerometer model of the scenario at temp_c.
AccelBscModel truth_at(const TriadErrorSpec& a, double temp_c) {
  AccelBscModel m;
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    m.bias_mps2[i] = a.bias[i] + a.bias_vs_temp[k].value(temp_c);
    m.scale[i] = (a.scale_ppm[i] + a.scale_vs_temp_ppm[k].value(temp_c)) * 1e-6;
    m.scale_negative[i] = a.scale_negative_ppm[i] * 1e-6;
  }
  m.nonorth_rad = Eigen::Vector3d(a.misalignment_rad(1, 0), a.misalignment_rad(2, 0), a.misalignment_rad(2, 1));
  return m;
}

}  // namespace

TEST(CalibrationThermal, PolynomialsFollowTemperature) {
  const Session ses = run(thermal_lab(false));
  const ThermalCalibration t = fit_thermal_bsc(ses.intervals, options(ses.lab, false));
  ASSERT_EQ(t.groups.size(), 3u);
  ASSERT_EQ(t.points.size(), 6u);
  EXPECT_EQ(t.degree, 2);
  EXPECT_NEAR(t.temp_min_c, 10.0, 0.05);
  EXPECT_NEAR(t.temp_max_c, 40.0, 0.05);
  for (const ThermalGroup& g : t.groups) EXPECT_EQ(g.repetitions, 2);
  // Repeatability at the white-noise level of one 30-s-hold fit (~0.3 µg, ~0.45 ppm).
  EXPECT_LT(t.repeatability[2] / kMicroG_mps2, 1.0);
  EXPECT_LT(t.repeatability[5] * 1e6, 1.5);
  RecordProperty("repeatability_bias_z_ug", std::to_string(t.repeatability[2] / kMicroG_mps2));
  double worst_b = 0.0, worst_s = 0.0, worst_m = 0.0;
  for (double temp : {10.0, 17.5, 25.0, 32.5, 40.0}) {
    const AccelBscModel m = t.model_at(temp);
    const AccelBscModel tr = truth_at(ses.lab.imu.accel, temp);
    worst_b = std::max(worst_b, (m.bias_mps2 - tr.bias_mps2).cwiseAbs().maxCoeff() / kMicroG_mps2);
    worst_s = std::max(worst_s, (m.scale - tr.scale).cwiseAbs().maxCoeff() * 1e6);
    worst_m = std::max(worst_m, (m.nonorth_rad - tr.nonorth_rad).cwiseAbs().maxCoeff() / kArcsec_rad);
  }
  RecordProperty("worst_bias_ug", std::to_string(worst_b));
  RecordProperty("worst_scale_ppm", std::to_string(worst_s));
  EXPECT_LT(worst_b, 1.0);
  EXPECT_LT(worst_s, 2.0);
  EXPECT_LT(worst_m, 1.0);
  // Outside the range: clamped to the edge, and said so.
  bool clamped = false;
  const AccelBscModel hot = t.model_at(55.0, &clamped);
  EXPECT_TRUE(clamped);
  EXPECT_EQ(hot.bias_mps2, t.model_at(t.temp_max_c).bias_mps2);
}

TEST(CalibrationThermal, BsscAtEachTemperature) {
  const Session ses = run(thermal_lab(true));
  const ThermalCalibration t = fit_thermal_bsc(ses.intervals, options(ses.lab, true));
  ASSERT_EQ(t.parameter_names.size(), 12u);
  ASSERT_EQ(t.points.size(), 6u);
  const AccelBscModel m = t.model_at(25.0);
  // BSSC with 30-s holds: σ(s⁻) ≈ 4 ppm per fit, ≈ 1.7 ppm at mid range (6 fits).
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(m.scale_negative[i] * 1e6, ses.lab.imu.accel.scale_negative_ppm[i], 6.0) << i;
}

TEST(CalibrationThermal, ZBiasOneDimensional) {
  const Session ses = run(thermal_lab(false));
  const ThermalCalibration t = fit_thermal_zbias(ses.chunks, options(ses.lab, false));
  EXPECT_TRUE(t.is_zbias());
  // The settling holds sweep the temperature continuously.
  EXPECT_GT(t.zbias_samples, 60);
  EXPECT_LT(t.temp_min_c, 10.5);
  EXPECT_GT(t.temp_max_c, 39.5);
  const TriadErrorSpec& a = ses.lab.imu.accel;
  const double g = ses.lab.gravity_mps2();
  double worst = 0.0;
  for (double temp = 12.0; temp <= 39.0; temp += 3.0) {
    // Level (z down): e_z = b_z(T) − g·s_z(T).
    const double truth = a.bias[2] + a.bias_vs_temp[2].value(temp) - g * (a.scale_ppm[2] + a.scale_vs_temp_ppm[2].value(temp)) * 1e-6;
    worst = std::max(worst, std::abs(t.zbias_at(temp) - truth) / kMicroG_mps2);
  }
  RecordProperty("worst_zbias_error_ug", std::to_string(worst));
  EXPECT_LT(worst, 1.0);
}

TEST(CalibrationThermal, DocumentRoundTripAndCorrection) {
  const Session ses = run(thermal_lab(false));
  CalibrationDocument d;
  d.method = CalibrationMethod::Thermal;
  d.imu_serial = "SIM-0001";
  d.thermal = fit_thermal_bsc(ses.intervals, options(ses.lab, false));
  d.temp_min_c = d.thermal->temp_min_c;
  d.temp_max_c = d.thermal->temp_max_c;
  const CalibrationDocument back = calibration_from_json(nlohmann::json::parse(to_json(d).dump()));
  ASSERT_TRUE(back.thermal.has_value());
  EXPECT_EQ(back.thermal->coeffs.size(), 9u);
  for (std::size_t j = 0; j < 9; ++j)
    for (std::size_t k = 0; k < 3; ++k)
      EXPECT_NEAR(back.thermal->coeffs[j][k], d.thermal->coeffs[j][k], 1e-12 * (1.0 + std::abs(d.thermal->coeffs[j][k])));
  EXPECT_EQ(back.thermal->points.size(), d.thermal->points.size());
  // A sample measured by the true model at 32 °C is corrected to the truth.
  const AccelBscModel tr = truth_at(ses.lab.imu.accel, 32.0);
  const Eigen::Vector3d f_true(3.0, -4.0, -8.1);
  ImuSample s;
  s.temp_c = 32.0;
  s.dv_mps = tr.measured(f_true) * 0.1;
  const unsigned flags = apply(back, s, 0.0, 0.0, 0.1);
  EXPECT_EQ(flags, 0u);
  EXPECT_LT((s.dv_mps / 0.1 - f_true).norm() / kMicroG_mps2, 2.0);
  s.temp_c = 60.0;
  EXPECT_EQ(apply(back, s, 0.0, 0.0, 0.1), static_cast<unsigned>(kCorrectionTemperatureClamped));
  // Strictness: an unknown key and a newer version are refused.
  nlohmann::json j = to_json(d);
  j["thermal"]["slope"] = 1;
  EXPECT_THROW((void)calibration_from_json(j), InputError);
  j = to_json(d);
  j["format_version"] = 2;
  try {
    (void)calibration_from_json(j);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("newer"), std::string::npos) << e.what();
  }
}

TEST(CalibrationThermal, RefusesDataWithoutTemperature) {
  Session ses = run(thermal_lab(false));
  for (StaticAverage& s : ses.intervals) s.temp_mean_c = s.temp_min_c = s.temp_max_c = kNaN;
  try {
    (void)fit_thermal_bsc(ses.intervals, options(ses.lab, false));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("temp_c"), std::string::npos) << e.what();
  }
}

// One oven temperature cannot give a temperature model (issue 13: it wrote
// "sd nan" into the document and exited 0): refused, pointing at the
// fixed-temperature method.
TEST(CalibrationThermal, RefusesASingleTemperatureSession) {
  LabScenario lab = thermal_lab(false);
  lab.oven.temperatures_c = {25.0};
  Session ses = run(lab);
  try {
    (void)fit_thermal_bsc(ses.intervals, options(ses.lab, false));
    FAIL() << "a one-temperature session gave a thermal model";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("one temperature"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--method bsc"), std::string::npos) << e.what();
  }
  ThermalOptions zo = options(ses.lab, false);
  try {
    (void)fit_thermal_zbias(ses.chunks, zo);
    FAIL() << "a one-temperature session gave a Z-bias polynomial";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("one temperature"), std::string::npos) << e.what();
  }
}
