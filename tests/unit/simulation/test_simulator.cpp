// The simulator against the mechanization: error-free 300 Hz data from a
// flight with turns, climbs and turbulence, mechanized from the true state
// with the simulator's true gravity, stays on the truth (issue 2 acceptance).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/formats/json_reader.hpp"
#include "engine/analysis/nav_check.hpp"
#include "engine/simulation/simulator.hpp"
#include "tests/unit/survey_scenario.hpp"

using namespace strapgrav;

namespace {

/// Two 15-km lines at 1500 m over a 60-km field, in turbulence.
Scenario short_flight() {
  Scenario s = test::short_flight_scenario(2, 15, 1500, 60);
  s.turbulence.vertical_accel_rms_mps2 = 0.5;
  s.turbulence.roll_rms_deg = 2.0;
  s.turbulence.pitch_rms_deg = 1.0;
  s.turbulence.yaw_rms_deg = 0.5;
  return make_ideal(s);
}

/// Mechanizes `duration` s from relative time t_start and returns the errors.
NavCheckResult mechanize_span(const Simulation& sim, double t_start, double duration, double rate) {
  const Trajectory& tr = sim.trajectory();
  NavState init = tr.at_rel(t_start).nav;
  init.time_s = t_start;  // relative time stamps: no 1e-7 s GPS-time rounding
  std::vector<ImuSample> imu;
  std::vector<NavState> truth;
  const long n = std::lround(duration * rate);
  const long k0 = std::lround(t_start * rate);
  for (long k = k0 + 1; k <= k0 + n; ++k) {
    const double t0 = static_cast<double>(k - 1) / rate, t1 = static_cast<double>(k) / rate;
    ImuSample s = tr.increments_rel(t0, t1);
    s.time_s = t1;
    imu.push_back(s);
    if (k % 30 == 0) {
      NavState ts = tr.at_rel(t1).nav;
      ts.time_s = t1;
      truth.push_back(ts);
    }
  }
  const DisturbedGravityModel g(sim.field());
  return check_navigation(init, imu, truth, g);
}

}  // namespace

TEST(Simulator, ErrorFreeDataMechanizesOntoTheTruth) {
  const Simulation sim(short_flight());
  // Start 100 s after take-off roll begins: climb, transit turns, a line with
  // turbulence follow.
  double t_air = 0;
  const Trajectory& tr = sim.trajectory();
  for (double t = 0; t < sim.path().duration_s; t += 1.0)
    if (tr.at_rel(t).nav.h_m > tr.at_rel(0).nav.h_m + 50.0) { t_air = t; break; }
  ASSERT_GT(t_air, 0.0);
  ASSERT_GT(sim.path().duration_s, t_air + 600.0);
  const NavCheckResult r = mechanize_span(sim, t_air, 600.0, 300.0);
  const double arcsec = 180.0 / M_PI * 3600.0;
  std::cout << "pos " << r.max_abs.pos_ned_m.transpose() << " m, vel "
            << r.max_abs.vel_ned_mps.transpose() << " m/s, att "
            << (r.max_abs.att_rad * arcsec).transpose() << " arcsec\n";
  EXPECT_EQ(r.compared, 6000);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(r.max_abs.pos_ned_m[i], 0.05) << i;
    EXPECT_LT(r.max_abs.vel_ned_mps[i], 1e-4) << i;
    EXPECT_LT(r.max_abs.att_rad[i] * arcsec, 0.1) << i;
  }
}

TEST(Simulator, FlightHasTurnsClimbsAndTurbulence) {
  const Simulation sim(short_flight());
  const Trajectory& tr = sim.trajectory();
  double max_roll = 0, max_climb = 0, max_vacc = 0, max_h = 0;
  for (double t = 0; t < sim.path().duration_s; t += 0.5) {
    const TruthPoint p = tr.at_rel(t);
    max_roll = std::max(max_roll, std::abs(p.euler_rad.x()));
    max_climb = std::max(max_climb, -p.nav.vel_ned_mps.z());
    max_vacc = std::max(max_vacc, std::abs(p.accel_ned_mps2.z()));
    max_h = std::max(max_h, p.nav.h_m);
  }
  EXPECT_GT(max_roll * 180 / M_PI, 15.0);   // banked turns between lines
  EXPECT_GT(max_climb, 3.0);                // climb to the line altitude
  EXPECT_GT(max_vacc, 0.5);                 // turbulence
  EXPECT_NEAR(max_h, 1500.0, 60.0);
  ASSERT_EQ(sim.path().lines.size(), 2u);
  for (const auto& l : sim.path().lines) EXPECT_GT(l.t_end_s - l.t_start_s, 100.0);
  // The aircraft ends parked and at rest.
  const TruthPoint end = tr.at_rel(sim.path().duration_s - 1.0);
  EXPECT_LT(end.nav.vel_ned_mps.norm(), 1e-9);
}

TEST(Simulator, IncrementsAreIntegralsOfTheRates) {
  // Splitting an interval in two must give the same increments up to the
  // second-order coning/sculling terms that a body-frame integral carries
  // (exact Δθ is additive; so is Δv in the body frame).
  const Simulation sim(short_flight());
  const Trajectory& tr = sim.trajectory();
  const double t0 = 900.0, t1 = t0 + 1.0 / 300.0, tm = 0.5 * (t0 + t1);
  const ImuSample whole = tr.increments_rel(t0, t1);
  const ImuSample a = tr.increments_rel(t0, tm), b = tr.increments_rel(tm, t1);
  EXPECT_LT((whole.dtheta_rad - a.dtheta_rad - b.dtheta_rad).norm(), 1e-16);
  EXPECT_LT((whole.dv_mps - a.dv_mps - b.dv_mps).norm(), 1e-14);
}

TEST(Simulator, BadScenarioNamesTheField) {
  auto expect_error = [](const std::string& text, const std::string& field) {
    try {
      (void)scenario_from_json(nlohmann::json::parse(text));
      FAIL() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expect_error(R"({"imu_rate_hz": 20})", "scenario.imu_rate_hz");
  expect_error(R"({"pattern": {"lines": "four"}})", "scenario.pattern.lines");
  expect_error(R"({"aircraft": {"bank_deg": 80}})", "scenario.aircraft.bank_deg");
  expect_error(R"({"airport": {"lat_deg": 50, "colour": 1}})", "scenario.airport.colour");
  expect_error(R"({"turbulence": {"band_lo_hz": 1.0, "band_hi_hz": 0.5}})", "scenario.turbulence.band_hi_hz");
  expect_error(R"({"truth_rate_hz": 7})", "scenario.truth_rate_hz");
  expect_error(R"({"aircraft": {"lever_arm_m": [1, 2]}})", "scenario.aircraft.lever_arm_m");
}

TEST(Simulator, ExampleScenarioParsesAndRoundTrips) {
  const Scenario s = scenario_from_json(parse_json_text(scenario_example_text(), "example"));
  const Scenario t = scenario_from_json(to_json(s));
  EXPECT_EQ(to_json(s).dump(), to_json(t).dump());
}
