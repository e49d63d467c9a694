// The lab calibration a survey crew makes before flying, for the tests that
// process navigation-grade flights: a BSC of the IMU from the 26
// face/edge/corner poses, 1 min each (tests/data/lab_bsc_26.json), at one
// oven temperature — what `strapgrav simulate-lab` and `strapgrav calibrate
// --method bsc` (with --gyro auto) do, in memory; or METHODS.md's BSC
// repeated at 10/20/30/40 °C (tests/data/lab_thermal_19h.json) and fitted
// as `strapgrav calibrate --method thermal --model bsc` (degree 2) does; or
// METHODS.md's look-up table from the 64-h two-axis session
// (tests/data/lab_lut_64h.json) as `strapgrav calibrate --method lut` does.
#pragma once

#include <cmath>
#include <vector>

#include "engine/calibration/calibration.hpp"
#include "engine/calibration/calibration_bsc.hpp"
#include "engine/calibration/lut_build.hpp"
#include "engine/calibration/pose_average.hpp"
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
/// 10/20/30/40 °C, or at `temperatures_c` when given) of the sensor (`imu`,
/// `lab_errors`).
inline CalibrationDocument lab_thermal_bsc(const ImuErrorSpec& imu, const LabErrorExtension& lab_errors,
                                           unsigned lab_seed, const std::vector<double>& temperatures_c = {}) {
  LabScenario lab = read_lab_scenario_file(STRAPGRAV_SOURCE_DIR "/tests/data/lab_thermal_19h.json");
  lab.imu = imu;
  lab.lab_errors = lab_errors;
  lab.seed = lab_seed;
  if (!temperatures_c.empty()) lab.oven.temperatures_c = temperatures_c;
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

/// The look-up table document of a lab session's level and grid holds, with
/// the defaults of `strapgrav calibrate --method lut` (LutOptions: TRP
/// space, 2 °C, 5° roll and 6° pitch nodes smoothed over 6 °C, 5° and 3°).
inline CalibrationDocument lab_lut_document(const LabSimulation& sim, const StaticIntervalDetector& det,
                                            const LabScenario& lab) {
  std::vector<PoseAverage> table_poses;
  for (const PoseAverage& p : average_holds(det, sim.holds(), 1.0))
    if (p.hold.pose.set == "level" || p.hold.pose.set == "grid") table_poses.push_back(p);
  LutOptions lo;
  lo.gravity_mps2 = lab.gravity_mps2();
  lo.latitude_rad = lab.site.lat_deg * M_PI / 180.0;
  CalibrationDocument lut;
  lut.method = CalibrationMethod::Lut;
  lut.imu_serial = lab.serial;
  lut.lut = build_lut(table_poses, lo);
  lut.temp_min_c = lut.lut->temp_min_c;
  lut.temp_max_c = lut.lut->temp_max_c;
  return lut;
}

/// The look-up table of METHODS.md's 64-h session (15 oven set points
/// −1 … 52 °C, level and 114-pose roll × pitch grid, tests/data/lab_lut_64h.json)
/// of the sensor (`imu`, `lab_errors`).
inline CalibrationDocument lab_lut(const ImuErrorSpec& imu, const LabErrorExtension& lab_errors, unsigned lab_seed) {
  LabScenario lab = read_lab_scenario_file(STRAPGRAV_SOURCE_DIR "/tests/data/lab_lut_64h.json");
  lab.imu = imu;
  lab.lab_errors = lab_errors;
  lab.seed = lab_seed;
  const LabSimulation sim(lab);
  const StaticIntervalDetector det = run_static_detector(sim);
  return lab_lut_document(sim, det, lab);
}

}  // namespace strapgrav::test
