// The IMU/GNSS time-offset check (issue 12, deliverable 3; DESIGN.md "Time
// base"): the estimator on a simulated flight with shifted GNSS times (both
// signs, 1 and 10 Hz, positions only), its "not determinable" cases, and
// `strapgrav process` refusing a shifted flight and restoring the product
// with gnss.time_offset_s.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <unistd.h>

#include "engine/core/error.hpp"
#include "engine/earth/earth.hpp"
#include "engine/formats/gravity_csv.hpp"
#include "engine/formats/json_reader.hpp"
#include "engine/formats/series_io.hpp"
#include "engine/processing/process.hpp"
#include "engine/processing/time_offset.hpp"
#include "engine/simulation/scenario.hpp"
#include "engine/simulation/simulator.hpp"
#include "tests/unit/cli_runner.hpp"

using namespace strapgrav;
namespace fs = std::filesystem;

namespace {

/// A compact survey (two 20-km lines, one turn, turbulence): ~35 min.
const char* kScenario = R"({
  "name": "time offset", "seed": 7, "imu_rate_hz": 200,
  "airport": {"static_pre_s": 300, "static_post_s": 300, "taxi_m": 300},
  "pattern": {"start_lat_deg": 50.03, "start_lon_deg": 10.03, "lines": 2, "length_km": 20,
              "spacing_km": 5, "ties": 0, "altitude_m": 1500},
  "turbulence": {"vertical_accel_rms_mps2": 0.3, "roll_rms_deg": 1.0, "pitch_rms_deg": 0.4},
  "gravity_field": {"origin_lat_deg": 50.1, "origin_lon_deg": 10.1, "extent_km": 60}
})";

/// The survey's recordings, GNSS at `gnss_rate_hz` (simulated once per rate).
const SimulatedRecordings& flight(double gnss_rate_hz) {
  static std::map<double, SimulatedRecordings> cache;
  auto it = cache.find(gnss_rate_hz);
  if (it == cache.end()) {
    nlohmann::json j = parse_json_text(kScenario, "scenario");
    j["gnss"] = {{"rate_hz", gnss_rate_hz}};
    it = cache.emplace(gnss_rate_hz, simulate_to_memory(Simulation(scenario_from_json(j)))).first;
  }
  return it->second;
}

/// The fixes with `dt_s` added to their times (a GNSS file in another time
/// base), those outside the IMU span dropped as load_flight_data does.
std::vector<GnssFix> shifted(const std::vector<GnssFix>& g, const std::vector<ImuSample>& imu, double dt_s) {
  std::vector<GnssFix> out;
  for (GnssFix f : g) {
    f.time_s += dt_s;
    if (f.time_s >= imu.front().time_s && f.time_s <= imu.back().time_s) out.push_back(f);
  }
  return out;
}

/// The fixes without velocities (a position-only PPK solution).
std::vector<GnssFix> positions_only(std::vector<GnssFix> g) {
  for (GnssFix& f : g) f.vel_ned_mps = f.sigma_vel_ned_mps = Eigen::Vector3d::Constant(kNaN);
  return g;
}

/// Wall time of one call, s.
template <class F>
double seconds_of(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// A straight, level, calm flight at `speed_mps` (no turn, no turbulence;
/// 0: parked): noise only in both recordings.
SimulatedRecordings straight_calm_flight(double duration_s, double speed_mps) {
  SimulatedRecordings r;
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double lat0 = 50.0 * kDeg_rad, dt = 0.01;
  const double g = earth::normal_gravity_ned(lat0, 1000.0).z();
  for (double t = dt; t <= duration_s; t += dt) {
    ImuSample s;
    s.time_s = 1e6 + t;
    s.dv_mps = Eigen::Vector3d(0.0, 0.0, -g * dt) + 2e-4 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    s.dtheta_rad = 1e-7 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    r.imu.push_back(s);
  }
  const earth::Radii rr = earth::radii(lat0);
  for (double t = 0.0; t <= duration_s; t += 1.0) {
    GnssFix f;
    f.time_s = 1e6 + t;
    f.lat_rad = lat0 + (speed_mps * t + 0.02 * n01(rng)) / (rr.meridian_m + 1000.0);
    f.lon_rad = 10.0 * kDeg_rad + 0.02 * n01(rng) / ((rr.prime_vertical_m + 1000.0) * std::cos(lat0));
    f.h_m = 1000.0 + 0.04 * n01(rng);
    r.gnss.push_back(f);
  }
  return r;
}

/// Runs `strapgrav ARGS`; the output, *status the exit status.
std::string cli(const std::string& args, int* status) { return test::run_cli(args, status); }

/// The offset a refusal names ("… time stamps are X s later|earlier …"), signed; NaN if none.
double refused_offset(const std::string& message) {
  const std::string key = "time stamps are ";
  const std::size_t p = message.find(key);
  if (p == std::string::npos) return kNaN;
  const double x = std::strtod(message.c_str() + p + key.size(), nullptr);
  return message.find(" s later than", p) != std::string::npos ? x : -x;
}

/// Writes fixes to a gnss.csv, positions only when asked.
void write_gnss(const std::vector<GnssFix>& fixes, const std::string& path) {
  GnssCsvWriter w(path);
  for (const GnssFix& f : fixes) w.write(f);
  w.close();
}

}  // namespace

// Shifts of either sign, small and large, with GNSS velocities at 1 Hz (the
// simulator's default) and 10 Hz: the estimate within 0.1 s of the shift.
TEST(TimeOffset, FindsTheShiftOfTheGnssTimes) {
  for (double rate_hz : {1.0, 10.0}) {
    const SimulatedRecordings& rec = flight(rate_hz);
    for (double dt : {18.0, -18.0, 0.2, 0.0, -61.3}) {
      TimeOffsetEstimate e;
      const double cost = seconds_of([&] { e = estimate_time_offset(rec.imu, shifted(rec.gnss, rec.imu, dt)); });
      ASSERT_TRUE(e.determinable) << rate_hz << " Hz, shift " << dt << ": " << e.note;
      EXPECT_NEAR(e.offset_s, dt, 0.1) << rate_hz << " Hz";
      EXPECT_GT(e.peak_correlation, 0.8);
      std::printf("[ measure ] %4.0f-Hz GNSS, shift %+6.1f s: estimated %+8.3f s, peak correlation %.3f, %.1f ms\n",
                  rate_hz, dt, e.offset_s, e.peak_correlation, 1e3 * cost);
    }
  }
}

// A position-only track (second differences of the positions) gives the
// offset as well, at 1 and 10 Hz.
TEST(TimeOffset, FindsTheShiftFromPositionsOnly) {
  for (double rate_hz : {1.0, 10.0}) {
    const SimulatedRecordings& rec = flight(rate_hz);
    for (double dt : {18.0, -18.0}) {
      const TimeOffsetEstimate e = estimate_time_offset(rec.imu, positions_only(shifted(rec.gnss, rec.imu, dt)));
      ASSERT_TRUE(e.determinable) << e.note;
      EXPECT_NEAR(e.offset_s, dt, 0.1) << rate_hz << " Hz, positions only";
      std::printf("[ measure ] %4.0f-Hz positions only, shift %+5.1f s: estimated %+8.3f s, peak correlation %.3f\n",
                  rate_hz, dt, e.offset_s, e.peak_correlation);
    }
  }
}

// Calm air (the turns alone carry the signal) and a noisy position-only
// 1-Hz track (5 cm white, 10 cm correlated): still within 0.1 s.
TEST(TimeOffset, TurnsAloneWithNoisyPositions) {
  nlohmann::json j = parse_json_text(kScenario, "scenario");
  j["turbulence"] = {{"vertical_accel_rms_mps2", 0.0}, {"roll_rms_deg", 0.0}, {"pitch_rms_deg", 0.0}};
  j["gnss"] = {{"rate_hz", 1.0}, {"white_pos_m", {0.05, 0.05, 0.1}}, {"corr_pos_m", {0.1, 0.1, 0.2}}};
  const SimulatedRecordings rec = simulate_to_memory(Simulation(scenario_from_json(j)));
  for (double dt : {18.0, -18.0}) {
    const TimeOffsetEstimate e = estimate_time_offset(rec.imu, positions_only(shifted(rec.gnss, rec.imu, dt)));
    ASSERT_TRUE(e.determinable) << e.note;
    EXPECT_NEAR(e.offset_s, dt, 0.1);
    std::printf("[ measure ] calm air, noisy 1-Hz positions only, shift %+5.1f s: estimated %+8.3f s, peak "
                "correlation %.3f\n",
                dt, e.offset_s, e.peak_correlation);
  }
}

// Nothing to compare: a straight calm flight, and a parked aircraft, are
// "not determinable" with a reason, and the check lets them through.
TEST(TimeOffset, NoMotionIsNotDeterminable) {
  const SimulatedRecordings calm = straight_calm_flight(1800.0, 100.0);
  const TimeOffsetEstimate e = estimate_time_offset(calm.imu, calm.gnss);
  EXPECT_FALSE(e.determinable);
  EXPECT_TRUE(std::isnan(e.offset_s));
  EXPECT_FALSE(e.note.empty());
  EXPECT_NO_THROW(check_time_offset(e, 0.0));
  const SimulatedRecordings still = straight_calm_flight(1800.0, 0.0);
  const TimeOffsetEstimate parked = estimate_time_offset(still.imu, still.gnss);
  EXPECT_FALSE(parked.determinable);
  EXPECT_FALSE(parked.note.empty());
  // Too short a common span for the ±120-s search.
  const SimulatedRecordings& rec = flight(1.0);
  std::vector<ImuSample> imu(rec.imu.begin(), rec.imu.begin() + 200 * 400);
  const TimeOffsetEstimate brief = estimate_time_offset(imu, rec.gnss);
  EXPECT_FALSE(brief.determinable);
  std::printf("[ measure ] straight calm flight: %s; parked: %s; 400 s: %s\n", e.note.c_str(), parked.note.c_str(),
              brief.note.c_str());
}

// The refusal names the offset, its direction and the gnss.time_offset_s
// that corrects it; 0.5 s and less passes.
TEST(TimeOffset, CheckRefusesAboveHalfASecondNamingTheCorrection) {
  TimeOffsetEstimate e;
  e.determinable = true;
  e.peak_correlation = 0.97;
  e.offset_s = 18.03;
  try {
    check_time_offset(e, 0.0);
    FAIL() << "an 18-s offset passed";
  } catch (const InputError& x) {
    const std::string m = x.what();
    EXPECT_NE(m.find("18.03 s later"), std::string::npos) << m;
    EXPECT_NE(m.find("\"time_offset_s\": -18.03"), std::string::npos) << m;
    EXPECT_NEAR(refused_offset(m), 18.03, 1e-9);
  }
  e.offset_s = -17.5;
  try {
    check_time_offset(e, 0.5);  // half a second applied already: the file is 18 s early
    FAIL() << "a -17.5-s offset passed";
  } catch (const InputError& x) {
    const std::string m = x.what();
    EXPECT_NE(m.find("17.50 s earlier"), std::string::npos) << m;
    EXPECT_NE(m.find("\"time_offset_s\": 18.00"), std::string::npos) << m;
  }
  e.offset_s = 0.45;
  EXPECT_NO_THROW(check_time_offset(e, 0.0));
}

// `strapgrav process` end to end: a GNSS file 18 s late or early (and one
// with positions only) is refused naming the offset to 0.5 s; 0.2 s is
// processed; gnss.time_offset_s = −18 gives the unshifted product back.
TEST(TimeOffset, ProcessRefusesAShiftedFlightAndAppliesAKnownOffset) {
  const fs::path d = fs::temp_directory_path() / ("strapgrav-toff-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "scenario.json") << kScenario;
  int status = 0;
  const std::string sim = (d / "sim").string();
  std::string out = cli("simulate --scenario " + (d / "scenario.json").string() + " --out " + sim + " --quiet", &status);
  ASSERT_EQ(status, 0) << out;
  const std::vector<GnssFix> fixes = read_gnss_csv(sim + "/gnss.csv");
  std::vector<GnssFix> late = fixes, early = fixes, slight = fixes;
  for (GnssFix& f : late) f.time_s += 18.0;
  for (GnssFix& f : early) f.time_s -= 18.0;
  for (GnssFix& f : slight) f.time_s += 0.2;
  write_gnss(late, (d / "late.csv").string());
  write_gnss(early, (d / "early.csv").string());
  write_gnss(slight, (d / "slight.csv").string());
  write_gnss(positions_only(late), (d / "late-positions.csv").string());
  nlohmann::json cfg = read_json_file(sim + "/config.json");
  cfg["gnss"]["time_offset_s"] = -18.0;
  std::ofstream(d / "corrected.json") << cfg.dump(2);

  auto process = [&](const std::string& gnss, const std::string& config, const std::string& name) {
    return cli("process --imu " + sim + "/imu.csv --gnss " + gnss + " --config " + config + " --quiet --out " +
                   (d / name).string(),
               &status);
  };
  const std::string config = sim + "/config.json";
  out = process(sim + "/gnss.csv", config, "unshifted");
  ASSERT_EQ(status, 0) << out;
  for (const auto& [file, expected] : std::vector<std::pair<std::string, double>>{
           {"late.csv", 18.0}, {"early.csv", -18.0}, {"late-positions.csv", 18.0}}) {
    out = process((d / file).string(), config, "refused");
    EXPECT_NE(status, 0) << file << " was processed";
    EXPECT_NEAR(refused_offset(out), expected, 0.5) << file << ": " << out;
    EXPECT_NE(out.find("gnss"), std::string::npos) << out;
    std::printf("[ measure ] %s refused, offset named %.2f s\n", file.c_str(), refused_offset(out));
  }
  EXPECT_FALSE(fs::exists(d / "refused" / "gravity.csv")) << "a refused flight half-wrote its product";

  out = process((d / "slight.csv").string(), config, "slight");
  EXPECT_EQ(status, 0) << out;
  out = process((d / "late.csv").string(), (d / "corrected.json").string(), "corrected");
  ASSERT_EQ(status, 0) << out;

  // The report records the estimate and the offset applied.
  auto time_offset = [&](const std::string& name) {
    std::ifstream in(d / name / "report.json");
    return nlohmann::json::parse(in).at("time_offset");
  };
  const nlohmann::json t_slight = time_offset("slight"), t_corrected = time_offset("corrected");
  EXPECT_NEAR(t_slight.at("estimated_s").get<double>(), 0.2, 0.1);
  EXPECT_EQ(t_slight.at("applied_s").get<double>(), 0.0);
  EXPECT_NEAR(t_corrected.at("estimated_s").get<double>(), 0.0, 0.1);
  EXPECT_EQ(t_corrected.at("applied_s").get<double>(), -18.0);
  EXPECT_GT(t_corrected.at("peak_correlation").get<double>(), 0.8);

  // The corrected flight's product is the unshifted one's.
  const auto a = read_gravity_csv((d / "unshifted" / "gravity.csv").string());
  const auto b = read_gravity_csv((d / "corrected" / "gravity.csv").string());
  ASSERT_EQ(a.size(), b.size());
  double worst = 0.0;
  std::size_t compared = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].time_s, b[i].time_s, 1e-6);
    if (!std::isfinite(a[i].dg_mgal.z()) || !std::isfinite(b[i].dg_mgal.z())) continue;
    worst = std::max(worst, std::abs(a[i].dg_mgal.z() - b[i].dg_mgal.z()));
    ++compared;
  }
  EXPECT_GT(compared, a.size() / 2);
  EXPECT_LE(worst, 0.05) << "mGal";
  std::printf("[ measure ] estimated %.3f s (0.2-s shift), %.3f s after time_offset_s = -18; "
              "largest dgd difference to the unshifted product %.2e mGal\n",
              t_slight.at("estimated_s").get<double>(), t_corrected.at("estimated_s").get<double>(), worst);
  fs::remove_all(d);
}
