/**
 * @file flight_path.hpp
 * @brief The survey flight as flown: a kinematic autopilot turns the scenario
 *        (ground periods, taxi, take-off, climb, lines, tie lines, turns at a
 *        bank angle, descent, landing, taxi back) into sampled position and
 *        attitude, with band-limited turbulence added. The samples become the
 *        control points of the truth spline
 *        (engine/simulation/trajectory.hpp), so the autopilot needs to be
 *        plausible, not exact: the spline is the truth.
 */
#pragma once

#include <string>
#include <vector>

#include "engine/simulation/scenario.hpp"

namespace strapgrav {

/// One planned survey line as flown (times relative to the scenario start).
struct FlownLine {
  std::string id;       ///< "L1", "L2", … for lines, "T1", … for tie lines
  double t_start_s;     ///< the aircraft passes the line's start
  double t_end_s;       ///< the aircraft passes the line's end
  double altitude_m;    ///< commanded height
  std::string plan_name;  ///< its name in the pattern's line plan (survey_pattern.hpp): "L101", "T1", …
};

/// A static ground period (times relative to the scenario start).
struct StaticPeriod {
  double t_start_s;  ///< start
  double t_end_s;    ///< end
};

/**
 * @brief The sampled flight: control points of the truth spline.
 *
 * Latitude and longitude are stored as offsets from (lat0, lon0) so that the
 * spline's derivatives do not lose digits to the large absolute values.
 */
struct FlightPath {
  double dt_s = 0.05;     ///< sample spacing
  double duration_s = 0;  ///< last sample time (relative)
  double lat0_rad = 0;    ///< reference latitude of the offsets
  double lon0_rad = 0;    ///< reference longitude of the offsets
  std::vector<double> dlat_rad, dlon_rad, h_m;  ///< position samples
  std::vector<double> roll_rad, pitch_rad, yaw_rad;  ///< attitude samples (yaw unwrapped)
  std::vector<FlownLine> lines;      ///< lines in order of flight
  StaticPeriod static_pre{};         ///< pre-flight static period
  StaticPeriod static_post{};        ///< post-flight static period
};

/// Spacing of the flight-path samples (spline control points), s.
inline constexpr double kFlightPathStep_s = 0.05;

/**
 * @brief Flies the scenario.
 * @throws InputError if the pattern cannot be flown (e.g. bank angle too
 *         small to turn, lines never reached)
 */
[[nodiscard]] FlightPath generate_flight_path(const Scenario& s);

}  // namespace strapgrav
