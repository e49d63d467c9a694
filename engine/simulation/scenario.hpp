/**
 * @file scenario.hpp
 * @brief The simulation scenario: airport and ground periods, aircraft,
 *        survey pattern, turbulence, gravity field, sensor and GNSS error
 *        models. Read from JSON (strict: unknown keys and out-of-range values
 *        are errors naming the field), echoed back as complete JSON.
 *
 * `strapgrav simulate --example` prints a complete commented scenario
 * (scenario_example_text()); every key and its unit is documented there.
 */
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/sensors/gnss_error_model.hpp"
#include "engine/simulation/gravity_field.hpp"
#include "engine/sensors/imu_error_spec.hpp"
#include "engine/sensors/temperature_profile.hpp"
#include "engine/sensors/lab_error_extension.hpp"

namespace strapgrav {

/// Parking position, runway and ground operations.
struct AirportSpec {
  double lat_deg = 50.0;            ///< parking position latitude
  double lon_deg = 10.0;            ///< parking position longitude
  double ground_h_m = 300.0;        ///< ellipsoidal height of the apron/runway
  double imu_height_m = 1.5;        ///< IMU reference point above the ground
  double parking_heading_deg = 0.0; ///< aircraft heading while parked
  double taxi_m = 600.0;            ///< taxi distance along the parking heading before the turn to the runway
  double runway_heading_deg = 90.0; ///< take-off direction
  double taxi_speed_mps = 6.0;      ///< ground speed while taxiing
  double static_pre_s = 900.0;      ///< static period before taxi (alignment, closure)
  double static_post_s = 900.0;     ///< static period after taxi back
};

/// Aircraft performance and installation.
struct AircraftSpec {
  double speed_mps = 90.0;          ///< survey (line) ground speed
  double transit_speed_mps = 100.0; ///< ground speed to and from the survey area
  double rotation_speed_mps = 45.0; ///< take-off rotation speed
  double climb_rate_mps = 5.0;      ///< climb and descent rate limit
  double bank_deg = 20.0;           ///< bank angle in turns between lines
  double accel_mps2 = 1.5;          ///< along-track acceleration limit in the air
  double takeoff_accel_mps2 = 2.0;  ///< take-off roll acceleration
  double angle_of_attack_deg = 2.5; ///< pitch above the flight path in the air
  double crab_deg = 0.0;            ///< yaw minus track in the air (steady wind crab)
  double roll_time_s = 1.5;         ///< time constant of roll (turn-rate) changes
  double vertical_time_s = 3.0;     ///< time constant of vertical-speed changes
  std::vector<double> lever_arm_m{0.0, 0.0, -1.5};  ///< IMU -> GNSS antenna, body FRD
};

/// Survey pattern: parallel lines and tie lines crossing them.
struct PatternSpec {
  double start_lat_deg = 50.05;    ///< start of line 1
  double start_lon_deg = 10.05;    ///< start of line 1
  double heading_deg = 0.0;        ///< heading of line 1 (lines alternate direction)
  int lines = 4;                   ///< number of parallel lines
  double length_km = 40.0;         ///< line length
  double spacing_km = 5.0;         ///< line spacing (to the right of line 1's heading)
  double altitude_m = 3000.0;      ///< ellipsoidal height of the lines
  std::vector<double> line_altitudes_m;  ///< optional per-line heights (altitude changes)
  int ties = 1;                    ///< number of tie lines (perpendicular, crossing all lines)
  double tie_spacing_km = 20.0;    ///< spacing of the tie lines along the lines
  double tie_altitude_m = 3000.0;  ///< tie-line height
  double run_in_km = 4.0;          ///< straight run-in and run-out beyond each line end
  int first_line = 1;              ///< first line flown (several flights share a pattern)
  int last_line = 0;               ///< last line flown (0 = all)
  bool fly_lines = true;           ///< fly lines first_line … last_line (false: tie lines only)
  bool fly_ties = true;            ///< fly the tie lines after the lines
};

/// Band-limited turbulence: sums of sinusoids with random phases.
struct TurbulenceSpec {
  double vertical_accel_rms_mps2 = 0.3;  ///< RMS vertical acceleration
  double roll_rms_deg = 1.0;             ///< RMS roll perturbation
  double pitch_rms_deg = 0.4;            ///< RMS pitch perturbation
  double yaw_rms_deg = 0.3;              ///< RMS yaw perturbation
  double band_lo_hz = 0.02;              ///< lower band edge
  double band_hi_hz = 0.5;               ///< upper band edge
  int components = 12;                   ///< sinusoids per channel
};

/// A complete simulation scenario.
struct Scenario {
  std::string name = "survey";      ///< free text
  unsigned seed = 1;                ///< master seed of every random process
  bool ideal = false;               ///< error-free sensors and GNSS (validation)
  double start_gps_s = 1047384000;  ///< GPS time of the start (continuous seconds since 1980-01-06)
  double imu_rate_hz = 300.0;       ///< IMU rate, 50 … 1000 Hz
  double truth_rate_hz = 10.0;      ///< rate of truth.csv
  AirportSpec airport;              ///< ground
  AircraftSpec aircraft;            ///< aircraft
  PatternSpec pattern;              ///< survey lines
  TurbulenceSpec turbulence;        ///< turbulence (zero RMS = calm)
  GravityFieldSpec gravity;         ///< synthetic gravity field
  /// IMU error model; without an "imu" key the navigation-grade profile,
  /// as the label and the example say (a default-constructed ImuErrorSpec is
  /// labelled navigation-grade but has no errors at all).
  ImuErrorSpec imu = imu_profile("navigation-grade");
  /// The lab simulator's extension of the accelerometer model (quadratic
  /// response, engine/sensors/lab_error_extension.hpp), applied in flight
  /// too, so that a flight and a lab session can simulate the same sensor
  /// (key "lab_errors", as in the lab scenario; none by default).
  LabErrorExtension lab_errors;
  TemperatureProfileSpec temperature;  ///< sensor temperature
  GnssErrorSpec gnss;               ///< GNSS errors and rate
};

/// Parses a scenario (strict); InputError names the field.
[[nodiscard]] Scenario scenario_from_json(const nlohmann::json& j);

/// Reads a scenario file (comments allowed).
[[nodiscard]] Scenario read_scenario_file(const std::string& path);

/// The complete scenario as JSON (what `simulate` writes as scenario.json).
[[nodiscard]] nlohmann::json to_json(const Scenario& s);

/// A complete, commented example scenario (JSON with // comments).
[[nodiscard]] const std::string& scenario_example_text();

}  // namespace strapgrav
