// Campaign closure table (issue 5, item 7 and its acceptance): a simulated
// Chile-like campaign calibrated from a simulated 64-hour lab session.
//
// The instrument. Flight and lab simulate one sensor: the one of
// tests/data/lab_lut_64h.json (its "imu" and "lab_errors": navigation-grade
// profile, Z thermal bias 1.5 µg/°C + 0.02 µg/°C² − 0.0015 µg/°C³, negative
// scale asymmetry, Z scale vs temperature, quadratic response = pose-
// dependent cross-coupling), with the lab error extension applied in flight
// too (Scenario::lab_errors). Two changes:
//  - the accelerometer in-run wander (bias instability, navigation-grade
//    B = 1 µg with τc 8 h) is reduced to kCampaignWander_ug, so that the
//    sensor's error is dominated by its thermal model, which is what a
//    calibration can remove: the acceptance's 0.15 mGal/h drift RMS asks
//    for a steadier sensor than Chile's (0.33 mGal/h after calibration);
//    B = 1 µg alone moves the Z bias by ~1.1 µg over Chile's mean 6.6 h;
//  - the Z thermal bias is scaled by kCampaignZThermalFactor for the
//    ~20 mGal RMS uncorrected closures of Chile.
//
// The lab session (tests/unit/campaign/campaign_lab.hpp): lab_lut_64h.json
// with the 26 BSC poses added at every temperature, run once per test
// binary; from it the TRP look-up table and the thermal BSC and BSSC.
//
// The campaign: 12 flights whose sensor temperatures span the Chile 2013
// ranges (minimum 14.8 … 33.5 °C, maximum 28.4 … 42.4 °C), warming from the
// pre- to the post-flight static period, at 200 kt on lines 20 km apart
// near Santiago, processed without correction and with each calibration
// (process_campaign_flight) into the closure table.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "engine/campaign/campaign_closure.hpp"
#include "engine/core/units.hpp"
#include "engine/earth/earth.hpp"
#include "engine/simulation/simulator.hpp"
#include "tests/unit/campaign/campaign_lab.hpp"
#include "tests/unit/test_support.hpp"

using strapgrav::test::file_bytes;
using strapgrav::test::kCampaignWander_ug;
using strapgrav::test::LabCalibrations;
using strapgrav::test::lab_calibrations;
using strapgrav::test::seconds_since;

using namespace strapgrav;

namespace {

/// One flight of the campaign.
struct FlightPlan {
  double temp_min_c;  ///< sensor temperature at the start (pre-flight static period)
  double temp_max_c;  ///< at the end (post-flight static period)
  int lines;          ///< survey lines
  double length_km;   ///< line length
  double altitude_m;  ///< line height
};

/// A Chile-like flight: 200 kt on lines 20 km apart; the sensor warms from
/// temp_min_c to temp_max_c (exponential warm-up, time constant 2/3 of the
/// flight, so that it is fastest after power-on as on the real flights).
Scenario flight_scenario(const FlightPlan& p, int index, double imu_rate_hz, double wander_ug) {
  Scenario s;
  s.name = "campaign flight " + std::to_string(index + 1);
  s.seed = 500u + static_cast<unsigned>(index);
  s.start_gps_s = 1047384000.0 + 2.0 * 86400.0 * index;  // 2013-03-15 12:00 + 2 days per flight
  s.imu_rate_hz = imu_rate_hz;
  s.airport.lat_deg = -33.39;
  s.airport.lon_deg = -70.79;
  s.airport.ground_h_m = 480.0;
  s.airport.static_pre_s = 900.0;
  s.airport.static_post_s = 900.0;
  s.airport.taxi_m = 300.0;
  s.aircraft.speed_mps = 103.0;  // ~200 kt
  s.aircraft.transit_speed_mps = 110.0;
  s.pattern.start_lat_deg = -33.30 + 0.01 * index;
  s.pattern.start_lon_deg = -70.70;
  s.pattern.heading_deg = index % 2 == 0 ? 0.0 : 90.0;
  s.pattern.lines = p.lines;
  s.pattern.length_km = p.length_km;
  s.pattern.spacing_km = 20.0;
  s.pattern.ties = 0;
  s.pattern.altitude_m = p.altitude_m;
  s.gravity.origin_lat_deg = -33.2;
  s.gravity.origin_lon_deg = -70.5;
  s.gravity.extent_km = 400.0;
  s.gravity.seed = 77;
  const LabScenario& lab = lab_calibrations(wander_ug).lab;
  s.imu = lab.imu;
  s.lab_errors = lab.lab_errors;
  // Duration first (the path does not depend on the temperature).
  const double duration_s = Simulation(s).path().duration_s;
  const double tau_s = duration_s / 1.5;
  s.temperature.ambient_c = p.temp_min_c;
  s.temperature.power_on_s = 0.0;
  s.temperature.warmup_tau_s = tau_s;
  s.temperature.operating_c = p.temp_min_c + (p.temp_max_c - p.temp_min_c) / (1.0 - std::exp(-duration_s / tau_s));
  return s;
}

struct CampaignRun {
  CampaignClosureTable table;
  CampaignSummary summary;
  double seconds = 0.0;
};

/// Simulates and processes the campaign. covariance_rate_hz: the config's
/// covariance propagation rate (NaN: the default, 10 Hz); wander_ug: the
/// sensor's in-run wander B.
CampaignRun run_campaign(const std::vector<FlightPlan>& plans, double imu_rate_hz, double covariance_rate_hz,
                         double wander_ug = kCampaignWander_ug) {
  const LabCalibrations& cal = lab_calibrations(wander_ug);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<CampaignVariant> variants{{"none", nullptr},
                                              {variant_name(*cal.bsc), cal.bsc},
                                              {variant_name(*cal.bssc), cal.bssc},
                                              {variant_name(*cal.lut), cal.lut}};
  CampaignRun r;
  r.table.variants.clear();
  for (const CampaignVariant& v : variants) r.table.variants.push_back(v.name);
  for (std::size_t i = 0; i < plans.size(); ++i) {
    const Simulation sim(flight_scenario(plans[i], static_cast<int>(i), imu_rate_hz, wander_ug));
    const SimulatedRecordings rec = simulate_to_memory(sim);
    FlightData d;
    d.imu = rec.imu;
    d.gnss = rec.gnss;
    d.imu_dt_s = 1.0 / imu_rate_hz;
    d.has_temperature = true;
    ProcessingConfig cfg = processing_config_from_json(processing_config_for(sim));
    if (std::isfinite(covariance_rate_hz)) cfg.covariance_rate_hz = covariance_rate_hz;
    char name[32];
    std::snprintf(name, sizeof name, "F%02zu", i + 1);
    r.table.flights.push_back(process_campaign_flight(name, d, cfg, variants));
    std::printf("%s done after %.1f s\n", name, seconds_since(t0));
    std::fflush(stdout);
  }
  r.summary = summarize(r.table);
  r.seconds = seconds_since(t0);
  return r;
}

/// The campaign's flights: sensor temperatures across the Chile 2013 ranges.
std::vector<FlightPlan> chile_like_plans() {
  // (T min, T max) pairs spanning 14.8 … 33.5 and 28.4 … 42.4 °C.
  const double temps[][2] = {{14.8, 28.4}, {16.5, 31.0}, {18.0, 33.5}, {19.5, 36.0}, {21.0, 34.5}, {22.5, 38.0},
                             {24.0, 39.5}, {25.5, 37.0}, {27.0, 40.5}, {29.0, 42.4}, {31.0, 41.0}, {33.5, 40.0}};
  std::vector<FlightPlan> p;
  for (int i = 0; i < 12; ++i) {
    const auto k = static_cast<std::size_t>(i);
    // 300-km lines: 2:23 … 11:32 h (Chile: 2:41 … 10:53 h).
    const int lines = 2 + (i * 7) % 11;
    const double length_km = 300.0;
    p.push_back({temps[k][0], temps[k][1], lines, length_km, 1500.0 + 250.0 * (i % 4)});
  }
  return p;
}

/// The acceptance checks.
void check_campaign(const CampaignRun& r) {
  const CampaignSummary& s = r.summary;
  std::printf("%s", format_campaign_table(r.table).c_str());
  std::printf("campaign: %zu flights x %zu variants in %.1f s\n", r.table.flights.size(), r.table.variants.size(),
              r.seconds);
  ASSERT_GE(r.table.flights.size(), 12u);
  ASSERT_EQ(s.closure_mgal.size(), 4u);
  for (const ColumnStatistics& c : s.closure_mgal) ASSERT_EQ(c.count, static_cast<int>(r.table.flights.size()));
  const ColumnStatistics &none = s.closure_mgal[0], &bsc = s.closure_mgal[1], &bssc = s.closure_mgal[2],
                         &lut = s.closure_mgal[3];
  const ColumnStatistics& lut_drift = s.drift_mgal_per_h[3];
  ::testing::Test::RecordProperty("closure_rms_none_mgal", std::to_string(none.rms));
  ::testing::Test::RecordProperty("closure_rms_bsc_mgal", std::to_string(bsc.rms));
  ::testing::Test::RecordProperty("closure_rms_bssc_mgal", std::to_string(bssc.rms));
  ::testing::Test::RecordProperty("closure_rms_lut_mgal", std::to_string(lut.rms));
  ::testing::Test::RecordProperty("drift_rms_lut_mgal_per_h", std::to_string(lut_drift.rms));
  // Chile-like: the sensor temperatures and the uncorrected closures.
  EXPECT_NEAR(s.temp_min_c.min, 14.8, 0.5);
  EXPECT_NEAR(s.temp_min_c.max, 33.5, 0.5);
  EXPECT_NEAR(s.temp_max_c.min, 28.4, 0.5);
  EXPECT_NEAR(s.temp_max_c.max, 42.4, 0.5);
  EXPECT_GT(none.rms, 10.0);
  EXPECT_LT(none.rms, 35.0);
  // Acceptance: the look-up table takes the campaign to the 1 mGal level.
  EXPECT_LE(lut.rms, 1.0);
  EXPECT_LE(lut_drift.rms, 0.15);
  // The parametric thermal models are visibly worse on the same flights.
  EXPECT_GT(bsc.rms, 2.0 * lut.rms);
  EXPECT_GT(bssc.rms, 2.0 * lut.rms);
  // The table shows all three corrections and the summary rows.
  const std::string text = format_campaign_table(r.table);
  for (const std::string& v : r.table.variants) EXPECT_NE(text.find(v), std::string::npos) << v;
  for (const char* row : {"\nmean", "\nmin", "\nmax", "\nsigma", "\nRMS"}) EXPECT_NE(text.find(row), std::string::npos);
  // Day of year from the GNSS time: 2013-03-15 is day 74, then every 2 days.
  for (std::size_t i = 0; i < r.table.flights.size(); ++i)
    EXPECT_EQ(r.table.flights[i].day_of_year, 74 + 2 * static_cast<int>(i));
}

}  // namespace

// The acceptance: 12 flights of Chile's durations (2:23 … 11:32 h, mean
// 6:51) and sensor temperatures. Bounded form (default, CI): 50 Hz IMU and
// the covariance propagated at 2 Hz (a quarter of the CPU of the default
// 10 Hz; the closures agree within 0.01 mGal on a test flight).
// STRAPGRAV_LONG=1: 100 Hz with the default processing config (6 min on
// one core). Measured with the processing of f3918c4, 100 Hz: closure RMS
// none / BSC / BSSC / LUT 22.96 / 11.16 / 10.99 / 0.42 mGal, drift RMS
// 4.544 / 2.138 / 2.107 / 0.074 mGal/h (Chile: 22.0 → 1.74 mGal, 3.69 →
// 0.33 mGal/h). Before the held vertical bias and the near-ground gravity
// process of issue 3 the LUT column was 1.24 mGal, 0.168 mGal/h: the
// processing's own closure floor (1.76 mGal RMS with an error-free IMU)
// was larger than the calibration residual. With the tables' temperature
// smoothing (LutOptions::t, σ 6 °C local-quadratic), bounded: LUT 0.58
// mGal, 0.092 mGal/h (0.48 before): on this quiet sensor (0.1 µg) with a
// cubic thermal bias the smoothing costs 0.1 mGal, where with the
// profile's 1 µg it saves 0.18 (ChileLikeClosuresWithTheProfilesWander_Long).
TEST(Campaign, ChileLikeClosuresWithLookUpTable) {
  const bool full = std::getenv("STRAPGRAV_LONG") != nullptr;
  check_campaign(run_campaign(chile_like_plans(), full ? 100.0 : 50.0, full ? kNaN : 2.0));
}

// Issue 16: the same campaign with the profile's own in-run wander (B =
// 1 µg, τ_c 8 h) instead of 0.1 µg. The issue asks for a look-up-table
// closure RMS ≤ 1.0 mGal and a drift RMS ≤ 0.2 mGal/h; but a closure is the
// bias change between the two parks, and the wander alone changes a
// Gauss–Markov bias of σ_GM = 1.076·B by √(2σ_GM²(1 − e^{−d/τ_c})) over a
// flight of d hours: 1.15 µg RMS (≈ 1.1 mGal) over these flights'
// durations, more than the target before any calibration residual. No
// processing lowers it (the drift correction removes it from the product,
// not from the closure). So this checks that the closures are what the
// sensor's wander and the 0.1-µg calibration residual make them, in
// quadrature, within the scatter of a 12-flight RMS. Measured (50 Hz):
// LUT closure RMS 1.084 mGal (predicted 1.24), drift RMS 0.185 mGal/h
// (predicted 0.220; Chile: 1.74, 0.33); before the tables' temperature
// smoothing 1.26 and 0.217 (predicted 1.18, 0.213). Long only (4–7.5 min at 50 Hz on a shared
// machine): STRAPGRAV_LONG=1.
TEST(Campaign, ChileLikeClosuresWithTheProfilesWander_Long) {
  if (std::getenv("STRAPGRAV_LONG") == nullptr) GTEST_SKIP() << "long (STRAPGRAV_LONG=1)";
  const double wander_ug = 1.0;
  const CampaignRun r = run_campaign(chile_like_plans(), 50.0, 2.0, wander_ug);
  std::printf("%s", format_campaign_table(r.table).c_str());
  const double tau_h = lab_calibrations(wander_ug).lab.imu.accel.bias_corr_time_s / 3600.0;
  const double sigma_gm_mgal = kGaussMarkovSigmaPerBiasInstability * wander_ug * kMicroG_mps2 / kMgal_mps2;
  double ss = 0.0, ss_drift = 0.0;
  for (const CampaignFlightRow& f : r.table.flights) {  // their durations
    const double var = 2.0 * sigma_gm_mgal * sigma_gm_mgal * (1.0 - std::exp(-f.duration_h / tau_h));
    ss += var;
    ss_drift += var / (f.duration_h * f.duration_h);
  }
  const double n = static_cast<double>(r.table.flights.size());
  // What the LUT leaves without the wander (the 0.1-µg campaign at the
  // same 50 Hz): 0.58 mGal, 0.092 mGal/h (ChileLikeClosuresWithLookUpTable).
  const double predicted = std::hypot(std::sqrt(ss / n), 0.58);
  const double predicted_drift = std::hypot(std::sqrt(ss_drift / n), 0.092);
  const ColumnStatistics& lut = r.summary.closure_mgal[3];
  const ColumnStatistics& lut_drift = r.summary.drift_mgal_per_h[3];
  std::printf("LUT closure RMS %.3f mGal (predicted from the wander %.3f), drift RMS %.3f mGal/h (predicted %.3f)\n",
              lut.rms, predicted, lut_drift.rms, predicted_drift);
  EXPECT_GT(lut.rms, 0.6 * predicted);
  EXPECT_LT(lut.rms, 1.5 * predicted);
  EXPECT_LT(lut_drift.rms, 1.5 * predicted_drift);
  EXPECT_LT(lut.rms, 1.74);          // better than Chile after calibration
  EXPECT_LT(lut_drift.rms, 0.33);
}

namespace {


/// The campaign sensor of the command-line test: navigation-grade with a
/// small in-run wander and a Z thermal bias.
const char* kCliImu = R"({"profile": "navigation-grade",
  "accel": {"bias_instability_ug": 0.1, "bias_vs_temp": {"z": {"ref_c": 20, "coeffs_ug": [1.5, 0.02]}}}})";

}  // namespace

// `strapgrav process --calibration` and `strapgrav campaign` end to end: a
// 1-D Z-bias calibration from a short lab session (simulate-lab, calibrate),
// two short warming flights (simulate), the report and the table.
TEST(Campaign, CommandLineProcessWithCalibrationAndCampaignTable) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("strapgrav_campaign_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string exe = STRAPGRAV_EXE;
  auto run = [&](const std::string& args) {
    return std::system((exe + " " + args + " > " + (dir / "out.txt").string() + " 2> " + (dir / "err.txt").string()).c_str());
  };
  {
    std::ofstream f(dir / "lab.json");
    f << R"({"name": "zbias lab", "serial": "SIM-CLI", "seed": 4, "rate_hz": 10,
      "oven": {"temperatures_c": [15, 25, 35, 45], "initial_c": 15, "settle_s": 600, "sensor_lag_s": 120},
      "poses": {"sets": ["level"], "hold_s": 60}, "imu": )"
      << kCliImu << "}\n";
  }
  ASSERT_EQ(run("simulate-lab --quiet --scenario " + (dir / "lab.json").string() + " --out " + (dir / "lab").string()), 0)
      << file_bytes(dir / "err.txt");
  const std::string k = (dir / "k.json").string();
  ASSERT_EQ(run("calibrate --quiet --method thermal --model zbias --input " + (dir / "lab").string() + " --out " + k), 0)
      << file_bytes(dir / "err.txt");
  for (const char* name : {"A", "B"}) {
    std::ofstream f(dir / (std::string(name) + ".json"));
    f << R"({"name": "cli flight", "seed": )" << (name[0] == 'A' ? 9 : 10) << R"(, "imu_rate_hz": 50,
      "start_gps_s": )" << (name[0] == 'A' ? "1047384000" : "1047556800") << R"(,
      "airport": {"static_pre_s": 600, "static_post_s": 600, "taxi_m": 300},
      "pattern": {"lines": 2, "length_km": 30, "spacing_km": 5, "ties": 0, "altitude_m": 2000},
      "temperature": {"ambient_c": 20, "operating_c": 40, "warmup_tau_s": 3600, "power_on_s": 0},
      "imu": )" << kCliImu << "}\n";
  }
  for (const char* name : {"A", "B"})
    ASSERT_EQ(run("simulate --quiet --scenario " + (dir / (std::string(name) + ".json")).string() + " --out " +
                  (dir / name).string()),
              0)
        << file_bytes(dir / "err.txt");
  const fs::path a = dir / "A";
  const std::string inputs =
      " --imu " + (a / "imu.csv").string() + " --gnss " + (a / "gnss.csv").string() + " --config " + (a / "config.json").string();
  ASSERT_EQ(run("process --quiet" + inputs + " --out " + (dir / "pa0").string()), 0) << file_bytes(dir / "err.txt");
  ASSERT_EQ(run("process --quiet" + inputs + " --calibration " + k + " --out " + (dir / "pa").string()), 0)
      << file_bytes(dir / "err.txt");
  // report.json names the calibration applied; every sample was corrected.
  const nlohmann::json rep = nlohmann::json::parse(file_bytes(dir / "pa" / "report.json"));
  ASSERT_TRUE(rep.contains("calibration"));
  EXPECT_EQ(rep["calibration"]["method"], "thermal (zbias)");
  EXPECT_EQ(rep["calibration"]["imu_serial"], "SIM-CLI");
  EXPECT_EQ(rep["calibration"]["file"], k);
  EXPECT_EQ(rep["calibration"]["samples_corrected"].get<long>(), rep["imu_samples"].get<long>());
  EXPECT_EQ(rep["calibration"]["samples_without_temperature"].get<long>(), 0);
  EXPECT_FALSE(nlohmann::json::parse(file_bytes(dir / "pa0" / "report.json")).contains("calibration"));
  // The correction removes most of the thermal closure (20 → 35 °C: ~25 µg of Z bias).
  const nlohmann::json c0 = nlohmann::json::parse(file_bytes(dir / "pa0" / "closure.json"));
  const nlohmann::json c1 = nlohmann::json::parse(file_bytes(dir / "pa" / "closure.json"));
  std::printf("closure without %.3f, with the zbias calibration %.3f mGal\n", c0["closure_mgal"].get<double>(),
              c1["closure_mgal"].get<double>());
  EXPECT_GT(std::abs(c0["closure_mgal"].get<double>()), 5.0);
  EXPECT_LT(std::abs(c1["closure_mgal"].get<double>()), 0.2 * std::abs(c0["closure_mgal"].get<double>()));

  // The campaign table: both flights, both variants; the closures are those of `process`.
  ASSERT_EQ(run("campaign --quiet --json --flights " + a.string() + " " + (dir / "B").string() + " --calibration " + k), 0)
      << file_bytes(dir / "err.txt");
  const nlohmann::json t = nlohmann::json::parse(file_bytes(dir / "out.txt"));
  ASSERT_EQ(t["variants"], nlohmann::json({"none", "thermal-zbias"}));
  ASSERT_EQ(t["flights"].size(), 2u);
  const nlohmann::json& fa = t["flights"][0];
  EXPECT_EQ(fa["name"], "A");
  EXPECT_EQ(fa["day_of_year"], 74);                // 2013-03-15
  EXPECT_EQ(t["flights"][1]["day_of_year"], 76);  // two days later
  // (the same computation; the last digits may differ between the processes)
  EXPECT_NEAR(fa["closures"][0]["closure_mgal"].get<double>(), c0["closure_mgal"].get<double>(), 1e-6);
  EXPECT_NEAR(fa["closures"][1]["closure_mgal"].get<double>(), c1["closure_mgal"].get<double>(), 1e-6);
  EXPECT_NEAR(fa["sensor_temp_min_c"].get<double>(), c0["sensor_temp_min_c"].get<double>(), 1e-9);
  EXPECT_NEAR(fa["duration_h"].get<double>(), c0["duration_h"].get<double>(), 1e-12);
  EXPECT_EQ(t["summary"]["closure_mgal"]["none"]["count"], 2);
  ASSERT_EQ(run("campaign --quiet --flights " + a.string() + " " + (dir / "B").string() + " --calibration " + k), 0);
  const std::string text = file_bytes(dir / "out.txt");
  for (const char* s : {"flight", "DOY", "thermal-zbias", "\nA ", "\nB ", "\nmean", "\nsigma", "\nRMS"})
    EXPECT_NE(text.find(s), std::string::npos) << s << "\n" << text;

  // Bad input: a clear one-line reason naming the file or directory.
  EXPECT_NE(run("campaign --quiet --flights " + (dir / "nowhere").string()), 0);
  EXPECT_NE(file_bytes(dir / "err.txt").find("nowhere: not a flight directory"), std::string::npos) << file_bytes(dir / "err.txt");
  EXPECT_NE(run("campaign --quiet --flights " + (dir / "lab").string()), 0);
  EXPECT_NE(file_bytes(dir / "err.txt").find("no gnss.csv"), std::string::npos) << file_bytes(dir / "err.txt");
  { std::ofstream(dir / "bad.json") << R"({"format": "strapgrav-calibration", "format_version": 1, "method": "lut"})"; }
  EXPECT_NE(run("process --quiet" + inputs + " --calibration " + (dir / "bad.json").string() + " --out " +
                (dir / "pb").string()),
            0);
  EXPECT_NE(file_bytes(dir / "err.txt").find("bad.json"), std::string::npos) << file_bytes(dir / "err.txt");
  EXPECT_NE(run("campaign --quiet --flights " + a.string() + " --calibration " + (dir / "missing.json").string()), 0);
  EXPECT_NE(file_bytes(dir / "err.txt").find("missing.json"), std::string::npos) << file_bytes(dir / "err.txt");
  fs::remove_all(dir);
}

TEST(Campaign, UtcDateFromGpsTime) {
  // The GPS epoch, and the start of the simulated flights (2013-03-15 12:00 GPS).
  UtcDate d = gps_to_utc_date(0.0);
  EXPECT_EQ(d.year, 1980);
  EXPECT_EQ(d.month, 1);
  EXPECT_EQ(d.day, 6);
  EXPECT_EQ(d.day_of_year, 6);
  d = gps_to_utc_date(1047384000.0);
  EXPECT_EQ(d.year, 2013);
  EXPECT_EQ(d.month, 3);
  EXPECT_EQ(d.day, 15);
  EXPECT_EQ(d.day_of_year, 74);
  // Leap seconds: GPS − UTC is 16 s in 2013 and 18 s since 2017-01-01.
  EXPECT_EQ(gps_minus_utc_s(1047384000.0), 16);
  EXPECT_EQ(gps_minus_utc_s(1.5e9), 18);
  EXPECT_EQ(gps_minus_utc_s(1.0), 0);
  // 2017-01-01 00:00:00 UTC is GPS 1167264018; GPS 1167264016 is 23:59:59
  // UTC of 2016-12-31 (day 366), before the leap second 23:59:60.
  d = gps_to_utc_date(1167264016.0);
  EXPECT_EQ(d.year, 2016);
  EXPECT_EQ(d.day_of_year, 366);
  d = gps_to_utc_date(1167264018.0);
  EXPECT_EQ(d.year, 2017);
  EXPECT_EQ(d.day_of_year, 1);
  EXPECT_THROW((void)gps_to_utc_date(-5.0), InputError);
  EXPECT_THROW((void)gps_to_utc_date(kNaN), InputError);
}

TEST(Campaign, ColumnStatisticsAndTableLayout) {
  // σ with n − 1: for mean m and σ over n values, RMS² = m² + σ²(n − 1)/n.
  const ColumnStatistics s = column_statistics({1.0, 2.0, 3.0, 6.0, kNaN});
  EXPECT_EQ(s.count, 4);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 6.0);
  EXPECT_DOUBLE_EQ(s.sigma, std::sqrt(14.0 / 3.0));
  EXPECT_DOUBLE_EQ(s.rms, std::sqrt(50.0 / 4.0));
  EXPECT_EQ(column_statistics({}).count, 0);
  EXPECT_TRUE(std::isnan(column_statistics({2.0}).sigma));

  Closure a;
  a.valid = true;
  a.closure_mgal = 20.0;
  a.duration_h = 2.5 + 1.0 / 120.0;  // 2:30:30 → 2:31 (rounded to the minute)
  a.drift_mgal_per_h = a.closure_mgal / a.duration_h;
  a.sensor_temp_min_c = 14.8;
  a.sensor_temp_max_c = 28.4;
  Closure b = a;
  b.closure_mgal = 0.5;
  b.drift_mgal_per_h = b.closure_mgal / b.duration_h;
  Closure bad;
  bad.note = "no post-flight static period";
  CampaignClosureTable t;
  t.variants = {"none", "lut-TRP"};
  t.flights.push_back(campaign_row("F01", 74, {a, b}));
  t.flights.push_back(campaign_row("F02", 76, {a, bad}));
  const CampaignSummary sum = summarize(t);
  EXPECT_EQ(sum.closure_mgal[0].count, 2);
  EXPECT_EQ(sum.closure_mgal[1].count, 1);
  EXPECT_DOUBLE_EQ(sum.closure_mgal[1].mean, 0.5);
  const std::string text = format_campaign_table(t);
  EXPECT_NE(text.find("2:31"), std::string::npos) << text;
  EXPECT_NE(text.find("F02 (lut-TRP): no post-flight static period"), std::string::npos) << text;
  EXPECT_NE(text.find("\nRMS"), std::string::npos);
  const nlohmann::json j = to_json(t);
  EXPECT_EQ(j["flights"][1]["closures"][1]["valid"], false);
  EXPECT_TRUE(j["flights"][1]["closures"][1]["closure_mgal"].is_null());
  EXPECT_EQ(j["summary"]["closure_mgal"]["lut-TRP"]["count"], 1);
  EXPECT_DOUBLE_EQ(j["summary"]["closure_mgal"]["none"]["mean"].get<double>(), 20.0);
}

TEST(Campaign, ScenarioLabErrorsRoundTripAndReachTheFlightSamples) {
  // The flight scenario takes the lab scenario's "lab_errors" key.
  nlohmann::json j = {{"name", "t"}, {"imu_rate_hz", 50},
                      {"lab_errors", {{"quadratic_ug_per_g2", {{"z", {0, 0, 40, 0, 25, -15}}}}}}};
  const Scenario s = scenario_from_json(j);
  const double q = kMicroG_mps2 / (kG0_mps2 * kG0_mps2);
  EXPECT_NEAR(s.lab_errors.quadratic_per_mps2[2][2], 40 * q, 1e-18);
  EXPECT_NEAR(scenario_from_json(to_json(s)).lab_errors.quadratic_per_mps2[2][4], 25 * q, 1e-18);
  EXPECT_FALSE(to_json(scenario_from_json({{"name", "t"}})).contains("lab_errors"));
  // The flight simulator adds them: on the ground (f ≈ (0, 0, −g)) the
  // z sensor reads q_zz·g² more than without.
  Scenario a;
  a.imu_rate_hz = 50.0;
  a.pattern.lines = 1;
  a.pattern.length_km = 5.0;
  a.airport.static_pre_s = 60.0;
  a.airport.static_post_s = 60.0;
  a.imu = imu_profile("navigation-grade");
  Scenario b = a;
  b.lab_errors = s.lab_errors;
  const SimulatedRecordings ra = simulate_to_memory(Simulation(a)), rb = simulate_to_memory(Simulation(b));
  ASSERT_EQ(ra.imu.size(), rb.imu.size());
  const ImuSample& sa = ra.imu[100];
  const ImuSample& sb = rb.imu[100];
  const double g = -sa.dv_mps.z() * a.imu_rate_hz;
  EXPECT_NEAR((sb.dv_mps.z() - sa.dv_mps.z()) * a.imu_rate_hz / kMicroG_mps2, 40.0 * g * g / (kG0_mps2 * kG0_mps2), 0.05);
  EXPECT_DOUBLE_EQ(sb.dv_mps.x(), sa.dv_mps.x());  // x and y have no quadratic terms here
  j["lab_errors"] = {{"quadratic", 1}};
  try {
    (void)scenario_from_json(j);
    ADD_FAILURE() << "unknown key accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lab_errors"), std::string::npos) << e.what();
  }
}

TEST(Campaign, CalibrationHookRestartsOnTheAlignmentPass) {
  // A 1-D Z-bias document: 10 µg at every temperature.
  CalibrationDocument d;
  d.method = CalibrationMethod::Thermal;
  d.imu_serial = "X";
  ThermalCalibration t;
  t.model = "zbias";
  t.zbias_coeffs = {10.0 * kMicroG_mps2};
  t.temp_min_c = 0.0;
  t.temp_max_c = 50.0;
  d.thermal = t;
  CalibrationHook h = make_calibration_hook(d, 0.02);
  auto sample = [](double time_s) {
    ImuSample s;
    s.time_s = time_s;
    s.temp_c = 20.0;
    return s;
  };
  for (double time_s : {1.02, 1.04, 1.06}) {  // the alignment period
    ImuSample s = sample(time_s);
    h.correct(s, 0.0, 0.0);
  }
  EXPECT_EQ(h.corrector->samples(), 3);
  ImuSample s = sample(1.0);  // the forward pass starts again at the first sample
  h.correct(s, 0.0, 0.0);
  EXPECT_EQ(h.corrector->samples(), 1);
  EXPECT_NEAR(s.dv_mps.z(), -10.0 * kMicroG_mps2 * 0.02, 1e-15);  // nominal interval for the first
  s = sample(1.1);                                                   // a 0.1-s gap
  h.correct(s, 0.0, 0.0);
  EXPECT_NEAR(s.dv_mps.z(), -10.0 * kMicroG_mps2 * 0.1, 1e-15);
  const nlohmann::json js = calibration_summary(h);
  EXPECT_EQ(js["method"], "thermal (zbias)");
  EXPECT_EQ(js["samples_corrected"], 2);
}
