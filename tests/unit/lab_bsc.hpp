// The lab calibration a survey crew makes before flying, for the tests that
// process navigation-grade flights: a BSC of the IMU from the 26
// face/edge/corner poses, 1 min each (tests/data/lab_bsc_26.json), at one
// oven temperature — what `strapgrav simulate-lab` and `strapgrav calibrate
// --method bsc` (with --gyro auto) do, in memory; or METHODS.md's BSC
// repeated at 10/20/30/40 °C (tests/data/lab_thermal_19h.json) and fitted
// as `strapgrav calibrate --method thermal --model bsc` (degree 2) does.
#pragma once

#include <cmath>

#include "engine/calibration/calibration.hpp"
#include "engine/calibration/calibration_bsc.hpp"
#include "engine/calibration/static_detection.hpp"
#include "engine/calibration/thermal_fit.hpp"
#include "engine/simulation/lab_scenario.hpp"
#include "engine/simulation/lab_simulation.hpp"

namespace strapgrav::test {

/// The BSC document of a lab session of the sensor (`imu`, `lab_errors`) at `temp_c`.
inline CalibrationDocument lab_bsc(const ImuErrorSpec& imu, const LabErrorExtension& lab_errors, double temp_c,
                                   unsigned lab_seed) {
  LabScenario lab = read_lab_scenario_file(STRAPGRAV_SOURCE_DIR "/tests/data/lab_bsc_26.json");
  lab.imu = imu;
  lab.lab_errors = lab_errors;
  lab.seed = lab_seed;
  lab.oven.temperatures_c = {temp_c};
  const LabSimulation sim(lab);
  const StaticIntervalDetector det = run_static_detector(sim);
  BscOptions o;
  o.gravity_mps2 = lab.gravity_mps2();
  o.latitude_rad = lab.site.lat_deg * M_PI / 180.0;
  CalibrationDocument doc;
  doc.method = CalibrationMethod::Bsc;
  doc.imu_serial = lab.serial;
  doc.bsc = fit_bsc(det.intervals(), o);
  doc.bsc->gyro_applied = doc.bsc->gyro_observable;  // --gyro auto
  doc.temp_min_c = doc.bsc->temp_min_c;
  doc.temp_max_c = doc.bsc->temp_max_c;
  return doc;
}

/// The thermal BSC document of METHODS.md's 19-h session (26 poses × 3 at
/// 10/20/30/40 °C) of the sensor (`imu`, `lab_errors`).
inline CalibrationDocument lab_thermal_bsc(const ImuErrorSpec& imu, const LabErrorExtension& lab_errors,
                                           unsigned lab_seed) {
  LabScenario lab = read_lab_scenario_file(STRAPGRAV_SOURCE_DIR "/tests/data/lab_thermal_19h.json");
  lab.imu = imu;
  lab.lab_errors = lab_errors;
  lab.seed = lab_seed;
  const LabSimulation sim(lab);
  const StaticIntervalDetector det = run_static_detector(sim);
  ThermalOptions o;  // the defaults of `strapgrav calibrate --method thermal --model bsc`
  o.bsc.gravity_mps2 = lab.gravity_mps2();
  o.bsc.latitude_rad = lab.site.lat_deg * M_PI / 180.0;
  CalibrationDocument doc;
  doc.method = CalibrationMethod::Thermal;
  doc.imu_serial = lab.serial;
  doc.thermal = fit_thermal_bsc(det.intervals(), o);
  doc.temp_min_c = doc.thermal->temp_min_c;
  doc.temp_max_c = doc.thermal->temp_max_c;
  return doc;
}

}  // namespace strapgrav::test
