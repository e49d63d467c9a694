// Issue 16 error budget: the acceptance flights of test_thermal_acceptance
// (tests/unit/processing/thermal_flight.hpp) with each error source
// switched off in turn, in the flight's sensor and so in its lab session
// (the same sensor model): white noise (accelerometer VRW, gyro ARW), GNSS
// (error-free fixes), in-run wander (bias instability and rate random walk),
// thermal (no bias vs temperature: nothing for the calibration to leave),
// triad (no scale factors, asymmetry or misalignments: nothing for the BSC
// to leave). Prints the table of the README ("Error budget") beside the
// floor of shared/LESSONS.md. Bounded form: the first two seeds at 100 Hz;
// STRAPGRAV_LONG=1: all five at 300 Hz. Measured at 300 Hz (bounded), D
// error RMS, mGal: none 0.824 (0.824); white noise off 0.705 (0.766); GNSS
// off 0.612 (0.647); wander off 0.780 (0.744); thermal off 0.824 (0.824);
// triad off 0.786 (0.760); all five off 0.074 (0.073).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "tests/unit/processing/thermal_flight.hpp"

using namespace strapgrav;
using namespace strapgrav::test;

namespace {

/// One row of the budget: a source and how it is switched off.
struct Source {
  const char* name;
  void (*off)(Scenario&);
};

void white_noise_off(Scenario& s) {
  s.imu.accel.white_noise.setZero();
  s.imu.gyro.white_noise.setZero();
}
void gnss_off(Scenario& s) { s.gnss.ideal = true; }
void wander_off(Scenario& s) {
  for (TriadErrorSpec* t : {&s.imu.accel, &s.imu.gyro}) {
    t->bias_instability.setZero();
    t->random_walk.setZero();
  }
}
void thermal_off(Scenario& s) {
  for (TriadErrorSpec* t : {&s.imu.accel, &s.imu.gyro}) {
    t->bias_vs_temp = {};
    t->scale_vs_temp_ppm = {};
  }
}
void triad_off(Scenario& s) {
  for (TriadErrorSpec* t : {&s.imu.accel, &s.imu.gyro}) {
    t->scale_ppm.setZero();
    t->scale_negative_ppm.setZero();
    t->misalignment_rad.setZero();
  }
}
void all_off(Scenario& s) {
  white_noise_off(s);
  gnss_off(s);
  wander_off(s);
  thermal_off(s);
  triad_off(s);
}

/// The calibrated acceptance flights of `seeds` with `off` applied, pooled.
PooledFigures budget_row(const std::vector<unsigned>& seeds, void (*off)(Scenario&)) {
  PooledFigures pooled;
  for (unsigned seed : seeds) {
    Scenario s = thermal_survey(seed);
    if (off) off(s);
    const ThermalFlight flight(s);
    const CalibrationDocument doc = separate_lab_thermal_bsc(s, seed + 5000u);
    const CalibrationHook hook = make_calibration_hook(doc, 1.0 / s.imu_rate_hz);
    pooled.add(flight.process(processed_as_calibrated(doc), hook.correct));
  }
  return pooled;
}

}  // namespace

TEST(ThermalErrorBudget, EachSourceSwitchedOffInTurn_Long) {
  std::vector<unsigned> seeds(std::begin(kThermalSeeds), std::end(kThermalSeeds));
  if (!long_run()) seeds.resize(2);
  const PooledFigures all = budget_row(seeds, nullptr);
  const double d_all = all.rms_error().z();
  std::printf("error budget, %zu flights of 4 h, thermal BSC, drift-corrected, D (mGal):\n", seeds.size());
  std::printf("| switched off | D error RMS | D sigma RMS | ratio | share (quadrature) |\n");
  std::printf("| none | %.3f | %.3f | %.2f | - |\n", d_all, all.rms_sigma().z(), all.ratio().z());
  const Source sources[] = {{"white noise", white_noise_off}, {"GNSS", gnss_off},
                            {"in-run wander", wander_off},    {"thermal", thermal_off},
                            {"triad", triad_off},             {"all five", all_off}};
  double d_none_left = 0.0;
  for (const Source& src : sources) {
    const PooledFigures r = budget_row(seeds, src.off);
    const double d = r.rms_error().z();
    const double share = std::sqrt(std::max(0.0, d_all * d_all - d * d));
    std::printf("| %s | %.3f | %.3f | %.2f | %.3f |\n", src.name, d, r.rms_sigma().z(), r.ratio().z(), share);
    EXPECT_LE(d, 1.1 * d_all) << src.name;  // no source, switched off, makes it worse
    if (std::string(src.name) == "all five") d_none_left = d;
  }
  // With every source off, what is left is the processing itself.
  EXPECT_LT(d_none_left, 0.25);
}
