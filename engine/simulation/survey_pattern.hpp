/**
 * @file survey_pattern.hpp
 * @brief The planned lines and tie lines of a scenario's pattern: where the
 *        autopilot (flight_path.hpp) flies them, and the crew's line plan of
 *        the pattern that `simulate` writes (lines_plan.csv, issue 14).
 *
 * The geometry is the autopilot's: a flat north/east frame around the
 * airport (metres = radians × the meridian and parallel radii at the
 * airport's ground height), lines of pattern.length_km spaced spacing_km to
 * the right of line 1's heading, flown in alternating directions; tie lines
 * across all of them, 1.5 km beyond the outer lines. Each line is straight
 * in that frame, as the autopilot flies it.
 *
 * Plan names are what automatic detection calls the lines of a flight that
 * flies the whole pattern (processing/line_classification.hpp): lines
 * `L101`, `L102`, … in order of their offset to the right of the "forward"
 * direction (the line axis within [−67.5°, 112.5°) of north), ties `T1`, `T2`,
 * … in order along it. For a line-1 heading that is forward that is the
 * pattern order (line i is L(100+i), tie j is Tj); otherwise it is reversed.
 */
#pragma once

#include <string>
#include <vector>

#include "engine/simulation/scenario.hpp"

namespace strapgrav {

/// The autopilot's flat frame around the airport.
struct PatternFrame {
  double lat0_rad = 0.0;  ///< airport latitude
  double lon0_rad = 0.0;  ///< airport longitude
  double rn_m = 1.0;      ///< metres per radian of latitude
  double re_m = 1.0;      ///< metres per radian of longitude
};

/// The frame of a scenario (its airport).
[[nodiscard]] PatternFrame pattern_frame(const Scenario& s);

/// One planned line of the pattern, in the direction it is flown.
struct PatternLine {
  std::string id;          ///< the scenario's id: "L1", "L2", … lines, "T1", … ties (order of the pattern)
  std::string plan_name;   ///< its name in the line plan (and what detection calls it): "L101", "T1", …
  bool tie = false;        ///< a tie line
  int number = 0;          ///< line i (1-based) or tie j (1-based) of the pattern
  double a_n_m = 0.0, a_e_m = 0.0;  ///< start in the frame (north, east)
  double b_n_m = 0.0, b_e_m = 0.0;  ///< end in the frame
  double altitude_m = 0.0;          ///< commanded height
  double a_lat_deg = 0.0, a_lon_deg = 0.0;  ///< start, WGS84
  double b_lat_deg = 0.0, b_lon_deg = 0.0;  ///< end, WGS84
};

/**
 * @brief Every line and tie of the pattern (all pattern.lines lines and
 *        pattern.ties ties, whatever this flight flies), lines first, in
 *        pattern order.
 */
[[nodiscard]] std::vector<PatternLine> survey_pattern(const Scenario& s);

/// Writes the pattern's plan as a CSV of end points (formats/line_plan.hpp).
void write_pattern_plan(const Scenario& s, const std::string& path);

}  // namespace strapgrav
