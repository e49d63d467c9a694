// The lab session of test_campaign's Chile-like campaign (issue 5, item 7)
// and its calibrations, made once per test binary.
//
// The session: tests/data/lab_lut_64h.json (15 oven set points −1 … 52 °C,
// level + 114-pose roll × pitch grid, 1 min per pose, 64 h at 10 Hz) with
// the 26 BSC poses added at every temperature (30 min less settling, still
// 64 h), in memory (~2 s), with the campaign sensor: the file's, its
// accelerometer in-run wander reduced to kCampaignWander_ug and its Z
// thermal bias scaled by kCampaignZThermalFactor (test_campaign.cpp says
// why). From it: the TRP look-up table from the level and grid holds (the
// defaults of `strapgrav calibrate --method lut`, tests/unit/lab_bsc.hpp),
// and the thermal BSC and BSSC calibrations (`--method thermal --model
// bsc|bssc`, degree 2) from the 26-pose holds.
#pragma once

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <vector>

#include "engine/calibration/calibration.hpp"
#include "engine/calibration/static_detection.hpp"
#include "engine/calibration/thermal_fit.hpp"
#include "engine/core/units.hpp"
#include "engine/simulation/lab_scenario.hpp"
#include "engine/simulation/lab_simulation.hpp"
#include "tests/unit/lab_bsc.hpp"

namespace strapgrav::test {

/// In-run accelerometer bias instability B of the campaign sensor, µg.
inline constexpr double kCampaignWander_ug = 0.1;
/// The campaign sensor's Z thermal bias: lab_lut_64h.json's polynomial
/// (1.5 µg/°C + 0.02 µg/°C² − 0.0015 µg/°C³) times this factor, for
/// uncorrected closures of about 20 mGal RMS over the Chile temperature
/// ranges (Chile: 22.0; the cubic flattens the file's curve above 35 °C, and
/// with factor 1 the closures are about 12 mGal RMS).
inline constexpr double kCampaignZThermalFactor = 1.7;

/// Seconds of wall time since t0.
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The lab session of tests/data/lab_lut_64h.json with the campaign sensor
/// (in-run wander B = wander_ug).
inline LabScenario campaign_lab(double wander_ug) {
  LabScenario s = read_lab_scenario_file(STRAPGRAV_SOURCE_DIR "/tests/data/lab_lut_64h.json");
  s.imu.accel.bias_instability = Eigen::Vector3d::Constant(wander_ug * kMicroG_mps2);
  for (double& c : s.imu.accel.bias_vs_temp[2].coeffs) c *= kCampaignZThermalFactor;
  // The 26 face/edge/corner poses of BSC/BSSC at every temperature too (the
  // grid never turns the x or z axis up: BSSC needs every axis up and
  // down), paid for with 30 min less settling (1.7 h = 3.4 sensor time
  // constants): still a 64-h session.
  s.poses.sets = {"26", "level", "grid"};
  s.oven.settle_s -= 1800.0;
  return s;
}

/// The three calibrations of the session.
struct LabCalibrations {
  LabScenario lab;                                              ///< the session
  std::shared_ptr<const CalibrationDocument> lut, bsc, bssc;  ///< its look-up table, thermal BSC and BSSC
  double seconds = 0.0;  ///< simulation and calibration time
};

/// The thermal BSC (asymmetric: BSSC) document of the session's 26-pose
/// static intervals, as `strapgrav calibrate --method thermal` makes it.
inline CalibrationDocument thermal_document(const std::vector<StaticAverage>& intervals, const LabScenario& lab,
                                            bool asymmetric) {
  ThermalOptions to;  // the defaults of `strapgrav calibrate --method thermal` (degree 2)
  to.bsc.asymmetric = asymmetric;
  to.bsc.gravity_mps2 = lab.gravity_mps2();
  to.bsc.latitude_rad = lab.site.lat_deg * kDeg_rad;
  // The grid poses are 5° (roll) and 6° (pitch) apart: the default 5°
  // merging radius would take neighbours for one pose and split the
  // sequence into repetitions of two poses.
  to.bsc.pose_separation_deg = 2.0;
  CalibrationDocument d;
  d.method = CalibrationMethod::Thermal;
  d.imu_serial = lab.serial;
  d.thermal = fit_thermal_bsc(intervals, to);  // gyro_applied: the --gyro auto decision (> 3σ)
  d.temp_min_c = d.thermal->temp_min_c;
  d.temp_max_c = d.thermal->temp_max_c;
  return d;
}

/// The calibrations of the session with in-run wander B = wander_ug (each
/// made once per test binary).
inline const LabCalibrations& lab_calibrations(double wander_ug = kCampaignWander_ug) {
  static std::map<double, LabCalibrations> made;
  if (const auto it = made.find(wander_ug); it != made.end()) return it->second;
  const LabCalibrations& c = made[wander_ug] = [wander_ug] {
    const auto t0 = std::chrono::steady_clock::now();
    LabCalibrations r;
    r.lab = campaign_lab(wander_ug);
    const LabSimulation sim(r.lab);
    const StaticIntervalDetector det = run_static_detector(sim);
    // BSC/BSSC: the static intervals of the 26-pose holds (the pose log
    // says which); the table: the level and grid holds.
    std::vector<StaticAverage> intervals;
    for (const StaticAverage& a : det.intervals()) {
      const double mid = 0.5 * (a.t_start_s + a.t_end_s);
      for (const LabHold& h : sim.holds())
        if (mid > h.t_start_s && mid < h.t_end_s && h.pose.set != "level" && h.pose.set != "grid" &&
            h.pose.set != "settle") {
          intervals.push_back(a);
          break;
        }
    }
    r.lut = std::make_shared<const CalibrationDocument>(lab_lut_document(sim, det, r.lab));
    r.bsc = std::make_shared<const CalibrationDocument>(thermal_document(intervals, r.lab, false));
    r.bssc = std::make_shared<const CalibrationDocument>(thermal_document(intervals, r.lab, true));
    r.seconds = seconds_since(t0);
    std::printf("lab session %.1f h, %ld samples, %zu static intervals of the 26 poses, %zu table holds: "
                "calibrations in %.1f s\n",
                sim.duration_s() / 3600.0, sim.sample_count(), intervals.size(), static_cast<std::size_t>(r.lut->lut->samples), r.seconds);
    return r;
  }();
  return c;
}

}  // namespace strapgrav::test
