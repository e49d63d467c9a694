// Product filter and line detection.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/processing/line_detection.hpp"
#include "engine/math/lowpass.hpp"
#include "engine/simulation/simulator.hpp"

using namespace strapgrav;

TEST(Lowpass, HalfAmplitudeAtTheFilterLength) {
  const double dt = 1.0, L = 120.0;
  for (double period : {L, 3 * L, L / 3}) {
    std::vector<double> x(6000);
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::sin(2 * M_PI * static_cast<double>(i) * dt / period);
    const auto y = gaussian_lowpass(x, dt, L);
    double ax = 0, ay = 0;
    for (std::size_t i = 1000; i < 5000; ++i) { ax += x[i] * x[i]; ay += y[i] * y[i]; }
    const double gain = std::sqrt(ay / ax);
    const double expect = std::exp(-2 * M_PI * M_PI * std::pow(gaussian_sigma_for_length(L) / period, 2));
    EXPECT_NEAR(gain, expect, 2e-3) << period;
    if (period == L) {
      EXPECT_NEAR(gain, 0.5, 2e-3);
    }
  }
  // A constant passes unchanged, also at the ends and across missing samples.
  std::vector<double> c(300, 7.0);
  c[150] = std::nan("");
  const auto yc = gaussian_lowpass(c, 1.0, 120.0);
  EXPECT_NEAR(yc[0], 7.0, 1e-12);
  EXPECT_NEAR(yc[299], 7.0, 1e-12);
  EXPECT_TRUE(std::isnan(yc[150]));
}

TEST(LineDetection, FindsTheSimulatedLinesInOrder) {
  Scenario s;
  s.airport.static_pre_s = 60;
  s.airport.static_post_s = 60;
  s.pattern.lines = 3;
  s.pattern.length_km = 20;
  s.pattern.spacing_km = 4;
  s.pattern.ties = 1;
  s.pattern.start_lat_deg = 50.02;
  s.pattern.start_lon_deg = 10.02;
  s.gravity.enabled = false;
  s.pattern.altitude_m = 1500;
  s.pattern.tie_altitude_m = 1500;
  const Simulation sim(make_ideal(s));
  std::vector<TrackSample> tr;
  for (double t = 0; t <= sim.path().duration_s; t += 1.0) {
    const TruthPoint p = sim.trajectory().at_rel(t);
    tr.push_back({t, p.nav.vel_ned_mps.x(), p.nav.vel_ned_mps.y(), p.nav.vel_ned_mps.z()});
  }
  const auto lines = detect_lines(tr, LineDetectionConfig{});
  ASSERT_GE(lines.size(), 4u);  // 3 lines + 1 tie (transit legs may add more)
  // Every planned line is covered by one detected line in the same order.
  std::size_t k = 0;
  for (const FlownLine& fl : sim.path().lines) {
    while (k < lines.size() && tr[lines[k].last].time_s < fl.t_start_s) ++k;
    ASSERT_LT(k, lines.size()) << fl.id;
    const double a = tr[lines[k].first].time_s, b = tr[lines[k].last].time_s;
    EXPECT_LT(a, fl.t_start_s + 60.0) << fl.id;
    EXPECT_GT(b, fl.t_end_s - 60.0) << fl.id;
    ++k;
  }
}
