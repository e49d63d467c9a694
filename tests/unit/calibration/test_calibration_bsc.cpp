// BSC / BSSC acceptance (issue 5): 26 poses of 1 min, navigation-grade white
// noise (4 µg/√Hz), data following the BSC (BSSC) model: biases within 1 µg,
// scale factors within 2 ppm, non-orthogonalities within 1″; too few poses
// are refused with a clear message; gyro biases from the earth rate.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/calibration/calibration.hpp"
#include "engine/core/units.hpp"
#include "engine/simulation/lab_scenario.hpp"
#include "engine/simulation/lab_simulation.hpp"
#include "engine/formats/series_io.hpp"

using namespace strapgrav;

namespace {


/**
 * A navigation-grade sensor whose accelerometer errors follow the BSC
 * model exactly: turn-on bias, scale, lower-triangular misalignment
 * (yx 6″, zx −7″, zy 5″), the profile's white noise; no bias instability
 * or thermal terms (the lab is at the reference temperature, 20 °C).
 */
LabScenario bsc_lab(const std::vector<std::string>& sets, bool asymmetric, unsigned seed) {
  LabScenario s;
  s.rate_hz = 100.0;
  s.seed = seed;
  s.oven.temperatures_c = {20.0};
  s.oven.settle_s = 0.0;
  s.poses.sets = sets;
  s.poses.hold_s = 60.0;
  s.imu = imu_profile("navigation-grade");
  TriadErrorSpec& a = s.imu.accel;
  a.bias_instability.setZero();
  a.misalignment_rad(0, 1) = a.misalignment_rad(0, 2) = a.misalignment_rad(1, 2) = 0.0;
  a.scale_negative_ppm = asymmetric ? Eigen::Vector3d(60.0, -45.0, 90.0) : Eigen::Vector3d::Zero();
  s.imu.gyro.bias_instability.setZero();
  return s;
}

struct LabRun {
  std::vector<StaticAverage> intervals;
  LabScenario lab;
};

LabRun run_lab(const LabScenario& s) {
  const LabSimulation sim(s);
  const StaticIntervalDetector det = run_static_detector(sim);
  return {det.intervals(), s};
}

BscOptions options(const LabScenario& s, bool asymmetric) {
  BscOptions o;
  o.asymmetric = asymmetric;
  o.gravity_mps2 = s.gravity_mps2();
  o.latitude_rad = s.site.lat_deg * kDeg_rad;
  return o;
}

void expect_matches_truth(const BscResult& r, const TriadErrorSpec& a, bool asymmetric) {
  const AccelBscModel& m = r.accel;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(m.bias_mps2[i] / kMicroG_mps2, a.bias[i] / kMicroG_mps2, 1.0) << "bias " << i << " µg";
    EXPECT_NEAR(m.scale[i] * 1e6, a.scale_ppm[i], 2.0) << "scale " << i << " ppm";
    if (asymmetric) {
      EXPECT_NEAR(m.scale_negative[i] * 1e6, a.scale_negative_ppm[i], 2.0) << "scale− " << i << " ppm";
    }
  }
  EXPECT_NEAR(m.nonorth_rad[0] / kArcsec_rad, a.misalignment_rad(1, 0) / kArcsec_rad, 1.0) << "yx arcsec";
  EXPECT_NEAR(m.nonorth_rad[1] / kArcsec_rad, a.misalignment_rad(2, 0) / kArcsec_rad, 1.0) << "zx arcsec";
  EXPECT_NEAR(m.nonorth_rad[2] / kArcsec_rad, a.misalignment_rad(2, 1) / kArcsec_rad, 1.0) << "zy arcsec";
}

/// Largest error in units of the acceptance tolerances (1 µg, 2 ppm, 1″).
double worst_error(const BscResult& r, const TriadErrorSpec& a, bool asymmetric) {
  double w = 0.0;
  for (int i = 0; i < 3; ++i) {
    w = std::max(w, std::abs(r.accel.bias_mps2[i] - a.bias[i]) / kMicroG_mps2);
    w = std::max(w, std::abs(r.accel.scale[i] * 1e6 - a.scale_ppm[i]) / 2.0);
    if (asymmetric) w = std::max(w, std::abs(r.accel.scale_negative[i] * 1e6 - a.scale_negative_ppm[i]) / 2.0);
  }
  const double m[3] = {a.misalignment_rad(1, 0), a.misalignment_rad(2, 0), a.misalignment_rad(2, 1)};
  for (int i = 0; i < 3; ++i) w = std::max(w, std::abs(r.accel.nonorth_rad[i] - m[i]) / kArcsec_rad);
  return w;
}

}  // namespace

TEST(CalibrationBsc, RecoversBscModelFrom26Poses) {
  const LabRun run = run_lab(bsc_lab({"26"}, false, 11));
  ASSERT_EQ(run.intervals.size(), 26u);
  const BscResult r = fit_bsc(run.intervals, options(run.lab, false));
  EXPECT_EQ(r.distinct_poses, 26);
  expect_matches_truth(r, run.lab.imu.accel, false);
  // The noise model is right: unit variance factor, residuals at the noise level.
  EXPECT_GT(r.sigma0, 0.5);
  EXPECT_LT(r.sigma0, 1.6);
  EXPECT_LT(r.rms_residual_mps2, 1.0 * kMicroG_mps2);
  const Eigen::VectorXd sig = r.sigmas();
  EXPECT_LT(sig[0], 0.5 * kMicroG_mps2);
  EXPECT_LT(sig[3] * 1e6, 1.0);
  RecordProperty("bias_sigma_ug", std::to_string(sig[0] / kMicroG_mps2));
  RecordProperty("scale_sigma_ppm", std::to_string(sig[3] * 1e6));
  RecordProperty("nonorth_sigma_arcsec", std::to_string(sig[6] / kArcsec_rad));
  RecordProperty("worst_error_in_tolerances", std::to_string(worst_error(r, run.lab.imu.accel, false)));
  // Gyro biases from the earth rate, within 4 σ of the truth.
  ASSERT_TRUE(r.gyro_estimated);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(r.gyro_bias_radps[i], run.lab.imu.gyro.bias[i], 4.0 * r.gyro_bias_sigma_radps[i]) << i;
  EXPECT_LT(r.gyro_bias_sigma_radps.maxCoeff(), 0.01 * kDegPerHour_radps);
}

TEST(CalibrationBsc, RepeatsWithinTolerancesOverSeeds) {
  // Five independent noise realisations: every parameter within its tolerance.
  double worst = 0.0;
  for (unsigned seed = 21; seed < 26; ++seed) {
    const LabRun run = run_lab(bsc_lab({"26"}, false, seed));
    const BscResult r = fit_bsc(run.intervals, options(run.lab, false));
    worst = std::max(worst, worst_error(r, run.lab.imu.accel, false));
  }
  RecordProperty("worst_error_in_tolerances", std::to_string(worst));
  EXPECT_LT(worst, 1.0);
}

TEST(CalibrationBsc, BsscRecoversNegativeScale) {
  // BSSC separates the bias from the two scale factors only through the
  // different reading levels of faces, edges and corners (±g, ±g/√2, ±g/√3),
  // so its σ are ~4.6× those of BSC (LESSONS.md) and it needs longer holds:
  // 20 min per pose (at 10 Hz: the σ of a mean depends on the hold time only).
  LabScenario lab = bsc_lab({"26"}, true, 12);
  lab.rate_hz = 10.0;
  lab.poses.hold_s = 1200.0;
  const LabRun run = run_lab(lab);
  ASSERT_EQ(run.intervals.size(), 26u);
  const BscResult r = fit_bsc(run.intervals, options(run.lab, true));
  ASSERT_EQ(r.parameter_count(), 12);
  expect_matches_truth(r, run.lab.imu.accel, true);
  RecordProperty("worst_error_in_tolerances", std::to_string(worst_error(r, run.lab.imu.accel, true)));
  RecordProperty("scale_negative_sigma_ppm", std::to_string(r.sigmas()[9] * 1e6));
  // The 9-parameter fit of the same data cannot absorb the asymmetry: its
  // residuals are far above the noise (LESSONS.md: 7–17 mGal for 50–120 ppm).
  const BscResult b = fit_bsc(run.intervals, options(run.lab, false));
  EXPECT_GT(b.rms_residual_mps2, 10.0 * r.rms_residual_mps2);
  EXPECT_GT(b.rms_residual_mps2, 3.0 * kMicroG_mps2);
  RecordProperty("bsc_misfit_rms_ug", std::to_string(b.rms_residual_mps2 / kMicroG_mps2));
}

TEST(CalibrationBsc, BsscWithOneMinuteHoldsIsNoiseLimited) {
  // With 1-min holds every BSSC parameter is within 3.5 σ of the truth, and
  // its bias σ is ~4.6× the BSC one on the same kind of data.
  const LabRun run = run_lab(bsc_lab({"26"}, true, 14));
  const BscResult r = fit_bsc(run.intervals, options(run.lab, true));
  const TriadErrorSpec& a = run.lab.imu.accel;
  Eigen::VectorXd truth(12);
  truth << a.bias, a.scale_ppm * 1e-6, a.misalignment_rad(1, 0), a.misalignment_rad(2, 0), a.misalignment_rad(2, 1),
      a.scale_negative_ppm * 1e-6;
  const Eigen::VectorXd z = (r.parameters - truth).cwiseQuotient(r.sigmas());
  EXPECT_LT(z.cwiseAbs().maxCoeff(), 3.5) << z.transpose();
  const LabRun sym = run_lab(bsc_lab({"26"}, false, 14));
  const BscResult b = fit_bsc(sym.intervals, options(sym.lab, false));
  const double ratio = r.sigmas()[0] / b.sigmas()[0];
  RecordProperty("bias_sigma_ratio_bssc_over_bsc", std::to_string(ratio));
  RecordProperty("bssc_bias_sigma_ug", std::to_string(r.sigmas()[0] / kMicroG_mps2));
  RecordProperty("bssc_scale_negative_sigma_ppm", std::to_string(r.sigmas()[9] * 1e6));
  EXPECT_GT(ratio, 3.5);
  EXPECT_LT(ratio, 6.0);
}

TEST(CalibrationBsc, RefusesTooFewPoses) {
  const LabRun run = run_lab(bsc_lab({"faces"}, false, 13));
  ASSERT_EQ(run.intervals.size(), 6u);
  for (bool asym : {false, true}) {
    try {
      (void)fit_bsc(run.intervals, options(run.lab, asym));
      FAIL() << "6 faces accepted";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("6 distinct poses"), std::string::npos) << m;
      EXPECT_NE(m.find(asym ? "bssc" : "bsc"), std::string::npos) << m;
    }
  }
  // Forcing the pose count through still names what is undetermined.
  BscOptions o = options(run.lab, false);
  o.min_distinct_poses = 6;
  try {
    (void)fit_bsc(run.intervals, o);
    FAIL() << "rank-deficient geometry accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nonorth"), std::string::npos) << e.what();
  }
}

TEST(CalibrationBsc, ModelInverseAndCorrector) {
  AccelBscModel m;
  m.bias_mps2 = Eigen::Vector3d(1e-4, -2e-4, 3e-4);
  m.scale = Eigen::Vector3d(40e-6, -30e-6, 50e-6);
  m.scale_negative = Eigen::Vector3d(60e-6, -40e-6, 80e-6);
  m.nonorth_rad = Eigen::Vector3d(6, -7, 5) * kArcsec_rad;
  const AccelBscCorrector c(m);
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(1, -2, -9.8), Eigen::Vector3d(-5, 5, 6), Eigen::Vector3d(0.1, 0.2, 0.3)}) {
    const Eigen::Vector3d y = m.measured(x);
    EXPECT_LT((m.corrected(y) - x).norm(), 1e-14);
    const double dt = 0.01;
    EXPECT_LT((c.correct_dv(y * dt, dt) - x * dt).norm(), 1e-16);
  }
  const nlohmann::json j = to_json(m, true);
  JsonObject o(j, "accel");
  const AccelBscModel back = accel_bsc_model_from_json(o, true);
  EXPECT_LT((back.bias_mps2 - m.bias_mps2).norm(), 1e-18);
  EXPECT_LT((back.nonorth_rad - m.nonorth_rad).norm(), 1e-18);
  EXPECT_LT((back.scale_negative - m.scale_negative).norm(), 1e-18);
}

TEST(CalibrationBsc, CommandLineSimulateCalibrateCorrect) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "strapgrav_test_calibrate_cli";
  fs::remove_all(dir);
  fs::create_directories(dir);
  LabScenario s = bsc_lab({"26"}, false, 31);
  s.rate_hz = 20.0;
  s.serial = "CLI-42";
  {
    std::ofstream f(dir / "lab_in.json");
    f << to_json(s).dump(2);
  }
  const std::string exe = STRAPGRAV_EXE;
  auto run = [&](const std::string& args) {
    return std::system((exe + " " + args + " > " + (dir / "out.txt").string() + " 2> " + (dir / "err.txt").string()).c_str());
  };
  ASSERT_EQ(run("simulate-lab --quiet --scenario " + (dir / "lab_in.json").string() + " --out " + (dir / "sess").string()), 0);
  ASSERT_EQ(run("calibrate --quiet --method bsc --input " + (dir / "sess").string() + " --out " + (dir / "k.json").string()), 0);
  const CalibrationDocument k = read_calibration((dir / "k.json").string());
  EXPECT_EQ(k.method, CalibrationMethod::Bsc);
  EXPECT_EQ(k.imu_serial, "CLI-42");
  ASSERT_TRUE(k.bsc.has_value());
  EXPECT_EQ(k.bsc->distinct_poses, 26);
  EXPECT_NEAR(k.temp_min_c, 20.0, 1e-9);
  expect_matches_truth(*k.bsc, s.imu.accel, false);
  // The corrected file: every static average has the norm of gravity.
  ASSERT_EQ(run("correct --quiet --calibration " + (dir / "k.json").string() + " --imu " + (dir / "sess" / "imu.csv").string() +
                " --out " + (dir / "c.csv").string()),
            0);
  const auto iv = detect_static_intervals(read_imu_csv((dir / "c.csv").string()));
  ASSERT_EQ(iv.size(), 26u);
  for (const StaticAverage& a : iv) EXPECT_NEAR((a.f_mps2.norm() - s.gravity_mps2()) / kMicroG_mps2, 0.0, 3.0);
  // Too few poses: a non-zero exit and a one-line reason.
  s.poses.sets = {"faces"};
  {
    std::ofstream f(dir / "faces.json");
    f << to_json(s).dump(2);
  }
  ASSERT_EQ(run("simulate-lab --quiet --scenario " + (dir / "faces.json").string() + " --out " + (dir / "faces").string()), 0);
  EXPECT_NE(run("calibrate --quiet --method bssc --input " + (dir / "faces").string() + " --out " + (dir / "f.json").string()), 0);
  auto err_text = [&] {
    std::ifstream e(dir / "err.txt");
    std::stringstream ss;
    ss << e.rdbuf();
    return ss.str();
  };
  EXPECT_NE(err_text().find("6 distinct poses"), std::string::npos) << err_text();
  EXPECT_FALSE(fs::exists(dir / "f.json"));
  // --pose-separation-deg reaches the pose grouping: a 70° radius leaves
  // 6 of the 26 poses, fewer than BSC needs.
  EXPECT_NE(run("calibrate --quiet --method bsc --pose-separation-deg 70 --input " + (dir / "sess").string() +
                " --out " + (dir / "m.json").string()),
            0);
  EXPECT_NE(err_text().find("6 distinct poses in 26 static intervals (directions closer than 70 deg merged)"),
            std::string::npos)
      << err_text();
  EXPECT_FALSE(fs::exists(dir / "m.json"));
  ASSERT_EQ(run("calibrate --quiet --method bsc --pose-separation-deg 2 --input " + (dir / "sess").string() +
                " --out " + (dir / "m.json").string()),
            0);
  EXPECT_EQ(read_calibration((dir / "m.json").string()).bsc->distinct_poses, 26);
  fs::remove_all(dir);
}
