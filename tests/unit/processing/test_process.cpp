// `strapgrav process` on simulated flights (issue 3 acceptance).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "engine/calibration/calibration.hpp"
#include "engine/core/time_interval.hpp"
#include "engine/core/units.hpp"
#include "engine/calibration/calibration_bsc.hpp"
#include "engine/earth/earth.hpp"
#include "engine/processing/gravity_product.hpp"
#include "engine/formats/json_reader.hpp"
#include "engine/simulation/lab_scenario.hpp"
#include "engine/simulation/lab_simulation.hpp"
#include "engine/processing/cross_coupling_variance.hpp"
#include "engine/processing/process.hpp"
#include "engine/analysis/product_evaluation.hpp"
#include "engine/simulation/simulator.hpp"
#include "tests/unit/processing/simulated_flight.hpp"
#include "tests/unit/survey_scenario.hpp"
#include "engine/calibration/static_detection.hpp"
#include "tests/unit/lab_bsc.hpp"

using namespace strapgrav;

namespace {

/// A survey of `lines` lines of `length_km` with turbulence at 2500 m.
Scenario survey(int lines, double length_km, unsigned seed) {
  Scenario s = test::survey_scenario(lines, length_km, seed);
  s.temperature.ambient_c = 35.0;  // thermally stable unless a test says otherwise
  s.temperature.operating_c = 35.0;
  return s;
}

/// The same survey with an error-free IMU: the GNSS noise alone.
Scenario survey_error_free_imu(int lines, double length_km, unsigned seed) {
  Scenario s = survey(lines, length_km, seed);
  s.imu = imu_profile("ideal");
  s.imu.ideal = false;  // the error generator runs, with no errors to apply
  return s;
}

ProcessingConfig config_for(const Simulation& sim) {
  return processing_config_from_json(processing_config_for(sim));
}

struct FlightRun {
  ProcessResult result;
  ProductAccuracy accuracy;
  SimulatedRecordings rec;
};

FlightRun run(const Scenario& s, const std::function<void(ProcessingConfig&)>& tweak = {},
              const ImuCorrection& correction = {}) {
  const Simulation sim(s);
  FlightRun r;
  r.rec = simulate_to_memory(sim);
  ProcessingConfig cfg = config_for(sim);
  if (tweak) tweak(cfg);
  r.result = process_flight(test::flight_data(r.rec, s), cfg, correction);
  r.accuracy = evaluate_product(r.result.products.rows, r.rec.truth, cfg.filter_length_s, r.result.statics);
  return r;
}

void print(const char* what, const FlightRun& r) {
  const auto& a = r.accuracy;
  std::printf("%s: %zu samples on %zu lines; error RMS N/E/D %.3f %.3f %.3f mGal, sigma RMS %.3f %.3f %.3f, "
              "signal RMS %.1f mGal\n",
              what, a.samples, r.result.products.lines.size(), a.rms_error_mgal.x(), a.rms_error_mgal.y(),
              a.rms_error_mgal.z(), a.rms_sigma_mgal.x(), a.rms_sigma_mgal.y(), a.rms_sigma_mgal.z(),
              a.rms_truth_mgal.z());
}

}  // namespace

TEST(Process, ErrorFreeFlightRecoversTheTruth) {
  const FlightRun r = run(make_ideal(survey(3, 40, 11)));
  print("error-free", r);
  ASSERT_GE(r.result.products.lines.size(), 3u);
  ASSERT_GT(r.accuracy.samples, 1000u);
  EXPECT_LT(r.accuracy.rms_error_mgal.z(), 0.1);
  EXPECT_LT(r.accuracy.rms_error_mgal.x(), 0.5);
  EXPECT_LT(r.accuracy.rms_error_mgal.y(), 0.5);
  ASSERT_TRUE(r.result.products.closure.valid) << r.result.products.closure.note;
  EXPECT_LT(std::abs(r.result.products.closure.closure_mgal), 0.2);
}

// Seed 31 taxis, holds on the runway and takes off through a rough
// near-ground field. Without the near-ground gravity process the filter
// cannot follow it: the error grows past the gate and, without the gate
// recovery, every later fix is rejected (6.8 mGal error, 4400 of 9400
// updates lost).
TEST(Process, ErrorFreeFlightRecoversFromARunOfRejections) {
  const FlightRun r = run(make_ideal(survey(3, 40, 31)), [](ProcessingConfig& c) { c.gravity_near_ground_band_m = 0; });
  print("error-free, runway hold, no near-ground process", r);
  const auto& st = r.result.statistics;
  std::printf("rejected %zu, recovered %zu, position updates %zu of %zu fixes\n", st.rejected, st.gate_recoveries,
              st.position_updates, r.result.gnss_fixes);
  EXPECT_GT(st.gate_recoveries, 0u);
  EXPECT_GT(st.position_updates, 8 * r.result.gnss_fixes / 10);
  EXPECT_LT(r.accuracy.rms_error_mgal.z(), 0.1);
}

// The same flight with the near-ground process (the default): the take-off
// is followed, nothing is rejected but the first fixes, and the misfit no
// longer reaches the biases and the tilt (horizontal 6.4 / 2.3 mGal without).
TEST(Process, NearGroundProcessFollowsARoughTakeOff) {
  const FlightRun r = run(make_ideal(survey(3, 40, 31)));
  print("error-free, runway hold", r);
  EXPECT_LT(r.result.statistics.rejected, 10u);
  EXPECT_LT(r.accuracy.rms_error_mgal.z(), 0.1);
  EXPECT_LT(r.accuracy.rms_error_mgal.x(), 0.5);
  EXPECT_LT(r.accuracy.rms_error_mgal.y(), 0.5);
}

namespace {
/// The navigation-grade filter model for an IMU simulated without errors, told
/// that its triad has no cross-coupling (a crew states what its calibration
/// left: here nothing), so that σ_D is the filter's and the GNSS's alone.
void error_free_imu_as_navigation_grade(ProcessingConfig& c) {
  c.imu = filter_imu_model("navigation-grade");
  c.imu.accel_cross_coupling_sigma_rad = 0.0;
}

void expect_navigation_grade(const FlightRun& r) {
  ASSERT_GT(r.accuracy.samples, 1000u);
  EXPECT_LE(r.accuracy.rms_error_mgal.z(), 1.0);
}

void expect_sigma_consistent(const FlightRun& r) {
  const double ratio = r.accuracy.rms_sigma_mgal.z() / r.accuracy.rms_error_mgal.z();
  EXPECT_GT(ratio, 0.5);
  EXPECT_LT(ratio, 2.0);
}
}  // namespace

// PPK GNSS noise with an error-free IMU: the product reaches the GNSS part
// of the noise floor and its σ (lowpass_variance.hpp) matches the error.
TEST(Process, PpkGnssWithAnErrorFreeImu) {
  const FlightRun r = run(survey_error_free_imu(3, 40, 21), error_free_imu_as_navigation_grade);
  print("error-free IMU, PPK GNSS 1.4 h", r);
  expect_navigation_grade(r);
  expect_sigma_consistent(r);
}

namespace {

/// What a survey crew does before the campaign: a BSC of the flight's IMU
/// at the sensor's operating temperature (tests/unit/lab_bsc.hpp), packaged
/// as process_flight's per-sample correction (the hook of `strapgrav process
/// --calibration`).
struct LabBsc {
  CalibrationHook hook;        ///< the per-sample correction
  double cross_coupling_rad;   ///< the σ of its z-axis non-orthogonality
};

LabBsc lab_bsc_of(const Scenario& flight, unsigned lab_seed) {
  const CalibrationDocument doc =
      test::lab_bsc(flight.imu, flight.lab_errors, flight.temperature.operating_c, lab_seed);
  return {make_calibration_hook(doc, 1.0 / flight.imu_rate_hz), calibration_cross_coupling_sigma_rad(doc)};
}

/// A navigation-grade flight as a crew processes it: BSC-corrected samples,
/// the σ of what the BSC left (as `process --calibration` resolves it) and
/// the closure's linear drift correction (ProcessingConfig::drift_correction).
FlightRun run_calibrated(const Scenario& s) {
  const LabBsc bsc = lab_bsc_of(s, s.seed + 1000u);
  return run(s, [&bsc](ProcessingConfig& c) {
    resolve_cross_coupling_sigma(c.imu, bsc.cross_coupling_rad);
    c.drift_correction = true;
  }, bsc.hook.correct);
}

}  // namespace

// Issue 3 acceptance with the whole navigation-grade profile (15–20 µg
// biases, 1 µg bias instability, 40–50 ppm scale factors, 5–10″ triad
// misalignments, 4 µg/√Hz, thermally stable), PPK GNSS. The triad's
// non-orthogonality (the symmetric part of the misalignment; a rotation of
// the whole triad is harmless) turns the aircraft's pitch in flight, a few
// degrees unlike on the ground, into a vertical error: uncorrected, the
// 1.4-h product is 3.0 mGal off (seed 21; 0.84 without the misalignment,
// 0.83 with only its antisymmetric part, 3.05 with only its symmetric part).
// No in-flight measurement separates it from δg (the filter has no
// misalignment states, and the pitch hardly changes on the lines), so the
// crew calibrates the IMU in the lab first (METHODS.md: "sensor triad
// misalignment/cross-coupling matter"). Measured with the BSC: 0.78 mGal
// (σ 0.64); without the drift correction 0.84.
TEST(Process, NavigationGradeSurvey) {
  const Scenario s = survey(3, 40, 21);
  const FlightRun raw = run(s);
  print("navigation-grade 1.4 h, uncalibrated", raw);
  EXPECT_GT(raw.accuracy.rms_error_mgal.z(), 2.0);  // what the calibration removes
  const FlightRun r = run_calibrated(s);
  print("navigation-grade 1.4 h, lab BSC, drift-corrected", r);
  expect_navigation_grade(r);
  expect_sigma_consistent(r);
}

// The 4-hour acceptance on three independent flights (seeds 22–24, each
// with its own lab session): the RMS over all their line samples ≤ 1 mGal,
// each σ consistent. Measured: 0.985 / 0.851 / 0.923 mGal (seed 25: 0.934),
// σ 0.725 (ratios 0.74–0.85). What separates them from the noise floor
// (4 µg/√Hz → 0.45 mGal; this GNSS model's white + 300-s Gauss–Markov
// vertical errors → 0.59 mGal with an error-free IMU; together ≈ 0.74):
// the bias wander that only the closures see (B = 1 µg: ~0.45 mGal RMS
// left after the linear drift correction over 4 h, in σ as a Brownian
// bridge). The BSC itself leaves little: on the 1.4-h flight of seed 21
// (no drift correction) BSC-corrected 0.84 mGal, the same flight simulated
// without any triad misalignment 0.84, every simulated triad error
// inverted exactly 0.70–0.71 mGal.
TEST(Process, NavigationGradeFourHourSurveys_Long) {
  double sum_sq = 0.0;
  std::size_t n = 0;
  for (unsigned seed : {22u, 23u, 24u}) {
    const FlightRun r = run_calibrated(survey(12, 70, seed));
    print(("navigation-grade 4 h, lab BSC, drift-corrected, seed " + std::to_string(seed)).c_str(), r);
    EXPECT_GT(r.result.end_s - r.result.start_s, 3.9 * 3600.0);
    ASSERT_GT(r.accuracy.samples, 1000u);
    expect_sigma_consistent(r);
    sum_sq += r.accuracy.rms_error_mgal.z() * r.accuracy.rms_error_mgal.z() * static_cast<double>(r.accuracy.samples);
    n += r.accuracy.samples;
  }
  const double rms = std::sqrt(sum_sq / static_cast<double>(n));
  std::printf("navigation-grade 4 h: RMS over the three flights %.3f mGal\n", rms);
  EXPECT_LE(rms, 1.0);
}

// Position-only GNSS (many PPK solutions give no velocity): the parked
// periods and the alignment come from the track (with_track_velocity), the
// filter takes positions only, and the product stays at the GNSS noise floor
// (measured: 0.601 mGal, with the velocities 0.591).
TEST(Process, PositionOnlyGnssIsProcessedFromTheTrack) {
  const Scenario s = survey_error_free_imu(3, 40, 21);
  const Simulation sim(s);
  const SimulatedRecordings rec = simulate_to_memory(sim);
  FlightData d = test::flight_data(rec, s);
  ProcessingConfig cfg = config_for(sim);
  cfg.imu = filter_imu_model("navigation-grade");
  const ProcessResult with_v = process_flight(d, cfg);
  for (GnssFix& f : d.gnss) {
    f.vel_ned_mps.setConstant(std::nan(""));
    f.sigma_vel_ned_mps.setConstant(std::nan(""));
  }
  const ProcessResult r = process_flight(d, cfg);
  EXPECT_EQ(r.statistics.velocity_updates, 0);
  EXPECT_GT(r.statistics.position_updates, 4000);
  ASSERT_EQ(r.statics.size(), with_v.statics.size());
  for (std::size_t k = 0; k < r.statics.size(); ++k) {
    // Within the track velocity's half-span (and the trim by it).
    EXPECT_NEAR(r.statics[k].t0_s, with_v.statics[k].t0_s, 2.0 * kTrackVelocityHalfSpan_s);
    EXPECT_NEAR(r.statics[k].t1_s, with_v.statics[k].t1_s, 2.0 * kTrackVelocityHalfSpan_s);
  }
  EXPECT_EQ(r.alignment.rfind("static (levelling and gyrocompassing", 0), 0u) << r.alignment;
  const ProductAccuracy a = evaluate_product(r.products.rows, rec.truth, cfg.filter_length_s, r.statics);
  std::printf("position-only GNSS, error-free IMU, 1.4 h: D %.3f mGal (sigma %.3f)\n", a.rms_error_mgal.z(),
              a.rms_sigma_mgal.z());
  EXPECT_LE(a.rms_error_mgal.z(), 1.0);
  EXPECT_TRUE(r.products.closure.valid) << r.products.closure.note;
}

// The track velocity itself: central differences of the positions, none
// across a gap.
TEST(Process, TrackVelocityFromPositions) {
  std::vector<GnssFix> g;
  const double lat0 = 50.0 * M_PI / 180.0;
  const earth::Radii rr = earth::radii(lat0);
  for (double t : {0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 30.0}) {
    GnssFix f;
    f.time_s = t;
    f.lat_rad = lat0 + 10.0 * t / (rr.meridian_m + 100.0);                            // 10 m/s north
    f.lon_rad = 5.0 * t / ((rr.prime_vertical_m + 100.0) * std::cos(lat0));          // 5 m/s east
    f.h_m = 100.0 - 2.0 * t;                                                         // 2 m/s down
    f.vel_ned_mps.setConstant(std::nan(""));
    g.push_back(f);
  }
  g[1].vel_ned_mps = Eigen::Vector3d(1, 2, 3);  // a measured velocity is kept
  const std::vector<GnssFix> v = with_track_velocity(g);
  EXPECT_EQ(v[1].vel_ned_mps, Eigen::Vector3d(1, 2, 3));
  for (std::size_t k : {0u, 2u, 4u, 7u}) {
    EXPECT_NEAR(v[k].vel_ned_mps.x(), 10.0, 1e-3) << k;
    EXPECT_NEAR(v[k].vel_ned_mps.y(), 5.0, 1e-3) << k;
    EXPECT_NEAR(v[k].vel_ned_mps.z(), 2.0, 1e-9) << k;
  }
  EXPECT_FALSE(v[8].has_velocity());  // 23 s from its neighbour
}

TEST(Process, PpkGnssWithAnErrorFreeImuFourHours_Long) {
  const FlightRun r = run(survey_error_free_imu(12, 70, 22), error_free_imu_as_navigation_grade);
  print("error-free IMU, PPK GNSS 4 h", r);
  EXPECT_GT(r.result.end_s - r.result.start_s, 3.9 * 3600.0);
  expect_navigation_grade(r);
  expect_sigma_consistent(r);
}

// A drift per hour needs hours of baseline: each static estimate carries
// ~0.3 mGal (the accelerometer noise over a 10-min park), so a 1-h flight
// alone gives ±0.4 mGal/h; this one flies 2.7 h. (The flight of seed 31,
// which takes off through the rough near-ground field of the
// run-of-rejections test, measures the drift as well, −3.14 mGal/h, but its
// product is 0.93 mGal off even without a drift: see the issue notes.)
TEST(Process, ZBiasDriftShowsInTheClosureAndIsRemoved) {
  // Error-free sensors but for a Z-accelerometer bias drifting 3 mGal/h
  // (1 mGal/°C with the sensor warming 3 °C/h). A positive Z bias makes the
  // sensed gravity weaker (z is down, f_z ≈ −g): the closure drift is −3 mGal/h.
  Scenario s = make_ideal(survey(8, 70, 32));
  s.ideal = false;
  s.gnss.ideal = true;
  s.imu = imu_profile("ideal");
  s.imu.ideal = false;
  s.imu.accel.bias_vs_temp[2].ref_c = 20.0;
  s.imu.accel.bias_vs_temp[2].coeffs = {1.0 * kMgal_mps2};
  s.temperature.ambient_c = 20.0;
  s.temperature.operating_c = 20.0;
  s.temperature.drift_c_per_h = 3.0;
  s.temperature.drift_start_s = 0.0;
  // Processed as a crew would: with the navigation-grade filter model.
  auto nav = [](ProcessingConfig& c) { c.imu = filter_imu_model("navigation-grade"); };
  const FlightRun plain = run(s, nav);
  const Closure& cl = plain.result.products.closure;
  ASSERT_TRUE(cl.valid) << cl.note;
  std::printf("closure %.3f mGal over %.3f h: drift %.3f mGal/h\n", cl.closure_mgal, cl.duration_h,
              cl.drift_mgal_per_h);
  EXPECT_NEAR(cl.drift_mgal_per_h, -3.0, 0.3);
  const FlightRun corrected = run(s, [&](ProcessingConfig& c) {
    nav(c);
    c.drift_correction = true;
  });
  print("drift-corrected", corrected);
  EXPECT_GT(plain.accuracy.rms_error_mgal.z(), 1.0);  // the drift is there without the correction
  EXPECT_LT(corrected.accuracy.rms_error_mgal.z(), 0.5);
}

TEST(Process, GnssOutageAndOutliersDoNotBreakTheRun) {
  Scenario s = make_ideal(survey(3, 40, 41));
  s.ideal = false;  // ideal IMU (make_ideal), GNSS with noise and outliers
  s.gnss.ideal = false;
  s.gnss.white_pos_m = Eigen::Vector3d::Constant(0.005);
  s.gnss.corr_pos_m = Eigen::Vector3d::Zero();
  s.gnss.white_vel_mps = Eigen::Vector3d::Constant(0.003);
  s.gnss.outlier_prob = 0.01;
  s.gnss.outlier_m = 5.0;
  // A 30 s outage in the middle of the first line.
  const Simulation probe(s);
  const FlownLine& l1 = probe.path().lines.front();
  const double gap_start = 0.5 * (l1.t_start_s + l1.t_end_s);
  s.gnss.outages.push_back({gap_start, 30.0});
  const FlightRun r = run(s, [](ProcessingConfig& c) {
    c.imu = filter_imu_model("ideal");
    c.raw = true;  // the smoother's own σ
  });
  print("outage and outliers", r);
  // Every injected outlier (a fix > 3 m from the IMU point) is rejected and reported.
  std::size_t outliers = 0, reported = 0;
  for (const GnssFix& f : r.rec.gnss) {
    const auto it = std::lower_bound(r.rec.truth.begin(), r.rec.truth.end(), f.time_s - 1e-6,
                                     [](const TruthRecord& t, double x) { return t.nav.time_s < x; });
    ASSERT_NE(it, r.rec.truth.end());
    const auto rr = earth::radii(f.lat_rad);
    const double d = std::hypot((f.lat_rad - it->nav.lat_rad) * rr.meridian_m,
                                (f.lon_rad - it->nav.lon_rad) * rr.prime_vertical_m * std::cos(f.lat_rad));
    if (d < 3.0) continue;
    ++outliers;
    for (const RejectedMeasurement& m : r.result.rejected)
      if (std::abs(m.time_s - f.time_s) < 1e-3 && m.kind == MeasurementKind::kPosition) {
        ++reported;
        break;
      }
  }
  EXPECT_GT(outliers, 5u);
  EXPECT_EQ(reported, outliers);
  // σ grows across the gap and the product stays good.
  const double t_gap = probe.scenario().start_gps_s + gap_start;
  double sigma_gap = 0, sigma_line = 1e9;
  for (const ProductRow& p : r.result.products.rows) {
    if (p.time_s > t_gap + 10 && p.time_s < t_gap + 20) sigma_gap = std::max(sigma_gap, p.sdg_mgal.z());
    if (p.time_s > t_gap - 200 && p.time_s < t_gap - 100) sigma_line = std::min(sigma_line, p.sdg_mgal.z());
  }
  std::printf("sigma D before the gap %.3f, in the gap %.3f mGal\n", sigma_line, sigma_gap);
  EXPECT_GT(sigma_gap, sigma_line);
}

namespace {
/// Largest |Δ dgd| between two runs' products on the lines, mGal.
double largest_line_difference_mgal(const FlightRun& a, const FlightRun& b) {
  EXPECT_EQ(a.result.products.rows.size(), b.result.products.rows.size());
  double worst = 0;
  for (std::size_t i = 0; i < std::min(a.result.products.rows.size(), b.result.products.rows.size()); ++i) {
    const ProductRow& x = a.result.products.rows[i];
    const ProductRow& y = b.result.products.rows[i];
    if (x.line.empty()) continue;
    worst = std::max(worst, std::abs(x.dg_mgal.z() - y.dg_mgal.z()));
  }
  return worst;
}
}  // namespace

TEST(Process, CovarianceRateDoesNotChangeTheProduct) {
  Scenario s = survey(2, 30, 51);
  const FlightRun a = run(s, [](ProcessingConfig& c) { c.covariance_rate_hz = 10.0; });
  const FlightRun b = run(s, [](ProcessingConfig& c) { c.covariance_rate_hz = 50.0; });
  ASSERT_EQ(a.result.products.rows.size(), b.result.products.rows.size());
  const double worst = largest_line_difference_mgal(a, b);
  std::printf("largest product difference 10 Hz vs 50 Hz covariance rate: %.4f mGal\n", worst);
  EXPECT_LT(worst, 0.05);
}

// Smoother epochs every second (the default) instead of every covariance
// epoch: the product low-passed at 120 s does not change.
TEST(Process, StoreIntervalDoesNotChangeTheProduct) {
  Scenario s = survey(2, 30, 52);
  const FlightRun a = run(s, [](ProcessingConfig& c) { c.store_interval_s = 0.0; });
  const FlightRun b = run(s, [](ProcessingConfig& c) { c.store_interval_s = 1.0; });
  ASSERT_EQ(a.result.products.rows.size(), b.result.products.rows.size());
  EXPECT_GT(a.result.statistics.stored_epochs, 5 * b.result.statistics.stored_epochs);
  const double worst = largest_line_difference_mgal(a, b);
  std::printf("largest product difference, smoother epochs every covariance epoch vs every 1 s: %.4f mGal "
              "(%zu vs %zu epochs)\n",
              worst, a.result.statistics.stored_epochs, b.result.statistics.stored_epochs);
  EXPECT_LT(worst, 0.05);
}

namespace {
std::string write_file(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "strapgrav_test_process";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

std::string imu_text(int n, double dt, int bad_line = -1, const std::string& bad = "") {
  std::string t = "time_s,dvx_mps,dvy_mps,dvz_mps,dthx_rad,dthy_rad,dthz_rad\n";
  for (int i = 1; i <= n; ++i) {
    if (i + 1 == bad_line) {
      t += bad + "\n";
      continue;
    }
    t += std::to_string(1000.0 + i * dt) + ",0,0,-0.0327,1e-7,0,-1e-7\n";
  }
  return t;
}

std::string gnss_text(double t0, double t1) {
  std::string t = "time_s,lat_deg,lon_deg,h_m,vn_mps,ve_mps,vd_mps\n";
  for (double x = t0; x <= t1; x += 1.0) t += std::to_string(x) + ",50,10,300,0,0,0\n";
  return t;
}

void expect_input_error(const std::string& imu, const std::string& gnss, const std::string& what) {
  try {
    (void)load_flight_data(imu, gnss);
    FAIL() << "accepted; expected: " << what;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(Process, BadInputIsRefusedNamingFileAndLine) {
  const std::string gnss = write_file("gnss.csv", gnss_text(1000, 1100));
  // Line 52 of imu.csv goes back in time.
  expect_input_error(write_file("back.csv", imu_text(30000, 0.0033, 52, "1000.01,0,0,-0.0327,0,0,0")), gnss,
                     "back.csv:52: time goes backwards");
  expect_input_error(write_file("dup.csv", imu_text(30000, 0.0033, 52, std::to_string(1000.0 + 50 * 0.0033) + ",0,0,0,0,0,0")),
                     gnss, "dup.csv:52: duplicated time stamp");
  expect_input_error(write_file("nan.csv", imu_text(30000, 0.0033, 40, "1000.13,0,nan,-0.0327,0,0,0")), gnss,
                     "nan.csv:40: column 'dvy_mps': missing value");
  expect_input_error(write_file("cols.csv", "time_s,dvx_mps,dvy_mps,dvz_mps,dthx_rad,dthy_rad\n1,0,0,0,0,0\n"), gnss,
                     "cols.csv:1: header: missing required column 'dthz_rad'");
  // A 1 s gap after sample 20000.
  std::string gap = imu_text(20000, 0.0033);
  for (int i = 1; i <= 5000; ++i) gap += std::to_string(1000.0 + 20000 * 0.0033 + 1.0 + i * 0.0033) + ",0,0,-0.0327,0,0,0\n";
  expect_input_error(write_file("gap.csv", gap), gnss, "gap.csv:20002: gap of");
  // The same with blank lines before it: the message still names the file's line.
  const std::size_t row2 = gap.find('\n', gap.find('\n') + 1) + 1;  // after the first data row
  const std::size_t later = gap.find('\n', 5000) + 1;
  const std::string blanks = std::string(gap, 0, row2).append("\n\n").append(gap, row2, later - row2).append("\n").append(gap, later);
  expect_input_error(write_file("gap_blank.csv", blanks), gnss, "gap_blank.csv:20005: gap of");
  // GNSS of another day.
  expect_input_error(write_file("ok.csv", imu_text(30000, 0.0033)), write_file("far.csv", gnss_text(90000, 90100)),
                     "far.csv: the GNSS fixes overlap the IMU span");
  expect_input_error(write_file("ok2.csv", imu_text(30000, 0.0033)), write_file("g_nan.csv", "time_s,lat_deg,lon_deg,h_m\n1000,50,x,300\n"),
                     "g_nan.csv:2: column 'lon_deg': not a number");
}

// Issue 13, defect 1: an absolute reference (g_mgal, a gravimeter tie) is
// turned into the disturbance g − γ; it was g + γ (≈ 1.96e6 mGal).
TEST(ProcessingConfig, AbsoluteReferenceGravityBecomesTheDisturbance) {
  const double lat_deg = 50.0345, h_m = 111.2;
  const double gamma_mgal = earth::normal_gravity_ned(lat_deg * kDeg_rad, h_m).z() / kMgal_mps2;
  ASSERT_GT(gamma_mgal, 9.8e5);
  auto config_with = [&](double g_mgal) {
    return processing_config_from_json(nlohmann::json::parse(
        R"({"reference":[{"lat_deg":50.0345,"lon_deg":8.57,"h_m":111.2,"g_mgal":)" + std::to_string(g_mgal) + "}]}"));
  };
  const ProcessingConfig c = config_with(gamma_mgal + 12.5);
  ASSERT_EQ(c.reference.size(), 1u);
  EXPECT_NEAR(c.reference[0].dg_mgal, 12.5, 1e-6);
  // A value thousands of mGal from normal gravity is refused naming the field.
  try {
    (void)config_with(gamma_mgal + 5000.0);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("reference[0].g_mgal"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("from normal gravity"), std::string::npos) << e.what();
  }
}
