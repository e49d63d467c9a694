// Issue 16 acceptance: accuracy with the whole sensor. 4-h flights
// (tests/unit/processing/thermal_flight.hpp) with the documented
// navigation-grade profile as it is (1 µg bias instability, 1.5 µg/°C +
// 0.02 µg/°C² Z thermal bias, 4 µg/√Hz, turn-on biases, scale factors,
// misalignments), a sensor temperature that follows a cabin (an hour of
// warm-up on a hot apron, 10–20 °C of cooling in the climb, swings on the
// lines, hot parking), and a thermal BSC (its own seed, 15/25/35/45/55 °C)
// or a look-up table (METHODS.md's 64-h session) from a separate lab session
// of the same sensor model, processed as a crew does (`process --calibration`, drift correction). Five seeds, listed.
// Bounded form at 100 Hz; STRAPGRAV_LONG=1 at the profile's 300 Hz.
#include <gtest/gtest.h>

#include <string>

#include "tests/unit/processing/thermal_flight.hpp"

using namespace strapgrav;
using namespace strapgrav::test;

namespace {

std::string seed_label(const char* what, unsigned seed) {
  return std::string(what).append(", seed ").append(std::to_string(seed));
}

}  // namespace

// The calibrated flights: dgd RMS against the truth and the σ ratio (error
// RMS / reported σ RMS) of N, E, D, pooled over the five flights' line
// samples; and the same flights uncalibrated, whose σ must cover their
// error (issue 16: the 6-h bench flight's 15 mGal is not called 1 mGal).
// Measured, 100 Hz / 300 Hz: D 0.811 / 0.824 mGal (per flight 0.72–0.91),
// ratios N/E/D 1.18 1.22 1.10 / 1.15 1.17 1.11 (D 0.45 while the held σ
// took 8 % of the profile's thermal drift, thermal_calibration_variance.hpp);
// uncalibrated D 27.0 / 26.8 mGal, ratio 1.14 / 1.14. N and E: 11–12 mGal
// with σ 9–10 (the gyro triad's tilt in turns, README "What σ means").
TEST(ThermalAcceptance, FourHourCabinFlightsWithASeparateLabCalibration_Long) {
  PooledFigures calibrated, raw;
  for (unsigned seed : kThermalSeeds) {
    const Scenario s = thermal_survey(seed);
    const ThermalFlight flight(s);
    const CalibrationDocument doc = separate_lab_thermal_bsc(s, seed + 5000u);
    const CalibrationHook hook = make_calibration_hook(doc, 1.0 / s.imu_rate_hz);
    const ThermalRun r = flight.process(processed_as_calibrated(doc), hook.correct);
    print_run(seed_label("thermal BSC, drift-corrected", seed), r);
    EXPECT_GT(r.result.end_s - r.result.start_s, 3.9 * 3600.0);
    EXPECT_GT(r.temp_max_c - r.temp_min_c, 10.0);  // the cabin swings
    ASSERT_GT(r.accuracy.samples, 1000u);
    calibrated.add(r);
    const ThermalRun u = flight.process();
    print_run(seed_label("uncalibrated", seed), u);
    raw.add(u);
  }
  const Eigen::Vector3d e = calibrated.rms_error(), q = calibrated.ratio();
  std::printf("pooled, thermal BSC: error RMS N/E/D %.3f %.3f %.3f mGal, sigma RMS %.3f %.3f %.3f, ratio %.2f %.2f %.2f\n",
              e.x(), e.y(), e.z(), calibrated.rms_sigma().x(), calibrated.rms_sigma().y(), calibrated.rms_sigma().z(),
              q.x(), q.y(), q.z());
  const Eigen::Vector3d ue = raw.rms_error(), uq = raw.ratio();
  std::printf("pooled, uncalibrated: error RMS N/E/D %.3f %.3f %.3f mGal, ratio %.2f %.2f %.2f\n", ue.x(), ue.y(),
              ue.z(), uq.x(), uq.y(), uq.z());
  EXPECT_LE(e.z(), 1.0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GE(q[k], 0.7) << "calibrated, component " << "NED"[k];
    EXPECT_LE(q[k], 1.4) << "calibrated, component " << "NED"[k];
    EXPECT_LE(uq[k], 1.4) << "uncalibrated, component " << "NED"[k];
  }
}

// The same five flights with a look-up table from METHODS.md's 64-h
// two-axis session of the same sensor model, a separate session per flight
// with its own seed (the lab's wander is a new realisation each time, as
// the thermal BSC's is above), built with `calibrate --method lut`'s
// defaults and processed as `process --calibration` does with a table,
// drift-corrected. The table states its own uncertainty: the lab session's
// wander between its temperature layers (thermal_calibration_variance.hpp)
// and its slope about level for the cross-coupling
// (cross_coupling_variance.hpp).
// Measured (2026-12-22), 100 Hz: D 0.897 mGal pooled (per flight
// 0.78–1.16), σ ratio N/E/D 1.22 / 1.20 / 0.80. Before the table's
// temperature smoothing and its own σ, with one session for all five
// flights: D 1.04 (100 Hz) / 1.12 (300 Hz), ratio D 0.38 / 0.41.
TEST(ThermalAcceptance, FourHourCabinFlightsWithSeparateLabLookUpTables_Long) {
  PooledFigures calibrated;
  for (unsigned seed : kThermalSeeds) {
    const Scenario s = thermal_survey(seed);
    const ThermalFlight flight(s);
    const CalibrationDocument doc = separate_lab_lut(s, seed + 6000u);
    ASSERT_FALSE(doc.lut->layers.empty());
    const CalibrationHook hook = make_calibration_hook(doc, 1.0 / s.imu_rate_hz);
    const ThermalRun r = flight.process(processed_as_calibrated(doc), hook.correct);
    print_run(seed_label("look-up table, drift-corrected", seed), r);
    ASSERT_GT(r.accuracy.samples, 1000u);
    calibrated.add(r);
  }
  const Eigen::Vector3d e = calibrated.rms_error(), q = calibrated.ratio();
  std::printf("pooled, look-up table: error RMS N/E/D %.3f %.3f %.3f mGal, sigma RMS %.3f %.3f %.3f, "
              "ratio %.2f %.2f %.2f\n", e.x(), e.y(), e.z(), calibrated.rms_sigma().x(), calibrated.rms_sigma().y(),
              calibrated.rms_sigma().z(), q.x(), q.y(), q.z());
  EXPECT_LE(e.z(), 1.0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GE(q[k], 0.7) << "component " << "NED"[k];
    EXPECT_LE(q[k], 1.4) << "component " << "NED"[k];
  }
}

// The 6-h bench flight (tests/data/survey_6h.json: the default warming
// sensor, 15 → 35 °C) processed uncalibrated, as deploy/bench.sh does: its
// error is many mGal and its σ must say so (issue 16: "the 6-h bench
// flight's 15 mGal is not called 1 mGal"). Bounded at 100 Hz. Measured
// at 300 Hz: D 14.93 mGal against σ 18.48 (ratio 0.81).
TEST(ThermalAcceptance, UncalibratedBenchFlightStatesItsError_Long) {
  Scenario s = read_scenario_file(STRAPGRAV_SOURCE_DIR "/tests/data/survey_6h.json");
  if (!long_run()) s.imu_rate_hz = 100.0;
  const ThermalRun r = ThermalFlight(s).process();
  print_run("6-h bench flight, uncalibrated", r);
  ASSERT_GT(r.accuracy.samples, 1000u);
  EXPECT_GT(r.accuracy.rms_error_mgal.z(), 5.0);  // not a 1-mGal flight
  EXPECT_GT(r.ratio.z(), 0.5);
  EXPECT_LE(r.ratio.z(), 1.4);  // and its σ says so
}
