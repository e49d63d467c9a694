/**
 * @file lab_scenario.hpp
 * @brief The specification of a laboratory calibration session (site,
 *        2-axis turntable, temperature chamber, pose sequence, sensor
 *        errors) and its strict JSON form (lab.json). The session it
 *        describes: engine/simulation/lab_simulation.hpp.
 *
 * `strapgrav simulate-lab --example` prints a complete commented scenario
 * (lab_scenario_example_text()).
 */
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/core/types.hpp"
#include "engine/core/units.hpp"
#include "engine/sensors/imu_error_spec.hpp"
#include "engine/sensors/lab_error_extension.hpp"

namespace strapgrav {

/// The laboratory site.
struct LabSiteSpec {
  double lat_deg = 52.3867;      ///< geodetic latitude
  double lon_deg = 9.7125;       ///< longitude
  double h_m = 60.0;             ///< ellipsoidal height of the IMU reference point
  double gravity_mps2 = kNaN;    ///< local scalar gravity |g|; NaN = WGS84 normal gravity at the site
  double xi_arcsec = 0.0;        ///< deflection of the vertical, north–south component ξ
  double eta_arcsec = 0.0;       ///< deflection of the vertical, east–west component η
};

/// The 2-axis turntable.
struct TurntableSpec {
  double azimuth_deg = 0.0;          ///< azimuth α_T of the outer axis, clockwise from north
  double max_rate_deg_per_s = 20.0;  ///< peak axis rate of a move
  double min_move_s = 2.0;           ///< shortest move (also between close poses)
};

/// The temperature chamber.
struct OvenSpec {
  std::vector<double> temperatures_c{20.0};  ///< oven set points, in session order
  double initial_c = kNaN;      ///< oven and sensor temperature at the start; NaN = first set point
  double settle_s = 10800.0;    ///< hold at the home pose after each change (plus the ramp time)
  double sensor_lag_s = 1800.0; ///< first-order time constant of the sensor behind the oven air (0 = none)
  double ramp_c_per_min = 0.0;  ///< oven ramp rate; 0 = a step
};

/// The pose sequence run at every temperature.
struct PoseSequenceSpec {
  /// Pose sets in order: "level" (the 4 horizontal poses: upright at the
  /// table azimuth and turned by 180°, upside down about either axis — the
  /// extra poses of the deflection adjustment), "faces" (6), "edges" (12),
  /// "corners" (8), "26" (= faces, edges, corners), "grid" (roll × pitch),
  /// "custom" (custom_poses).
  std::vector<std::string> sets{"26"};
  double hold_s = 60.0;     ///< static time per pose
  int repetitions = 1;      ///< runs of the sequence per temperature
  std::vector<double> grid_roll_deg;   ///< roll values of the grid
  std::vector<double> grid_pitch_deg;  ///< pitch values of the grid (run in a serpentine)
  std::vector<std::array<double, 2>> custom_poses_deg;  ///< (outer, inner) table angles, deg
};

/// A complete laboratory session.
struct LabScenario {
  std::string name = "lab session";  ///< free text
  std::string serial = "SIM-0001";   ///< IMU serial number (copied into calibrations)
  unsigned seed = 1;                 ///< master seed of the sensor noise
  double start_gps_s = 1047000000.0; ///< GPS time of the session start
  double rate_hz = 100.0;            ///< IMU output rate, 1 … 1000 Hz
  LabSiteSpec site;                  ///< site gravity and deflection
  TurntableSpec table;               ///< turntable
  OvenSpec oven;                     ///< temperature chamber
  PoseSequenceSpec poses;            ///< pose sequence
  ImuErrorSpec imu = imu_profile("navigation-grade");  ///< sensor errors (flight simulator model)
  LabErrorExtension lab_errors;      ///< lab-only errors

  /// The local scalar gravity actually used (resolves NaN), m/s².
  [[nodiscard]] double gravity_mps2() const;
};

/// Parses a lab scenario (strict: unknown keys are errors naming the path).
[[nodiscard]] LabScenario lab_scenario_from_json(const nlohmann::json& j);
/// Reads a lab scenario or the lab.json written by simulate-lab.
[[nodiscard]] LabScenario read_lab_scenario_file(const std::string& path);
/// The complete scenario as JSON (round-trips; gravity resolved).
[[nodiscard]] nlohmann::json to_json(const LabScenario& s);
/// A complete, commented example lab scenario (JSON with // comments).
[[nodiscard]] const std::string& lab_scenario_example_text();

}  // namespace strapgrav
