/**
 * @file line_classification.hpp
 * @brief Which straight and level legs (line_detection.hpp) are survey lines
 *        when the crew gave no plan, and their stable ids (issue 14).
 *
 * A survey is a pattern: parallel lines flown both ways and tie lines across
 * them, at survey height. Transits, approach and departure legs can be just
 * as straight and level, so a leg is a survey line only when
 * 1. it is straight and level for min_duration_s (the detector);
 * 2. its mean track is within max_axis_dev_deg of the pattern's main or
 *    cross axis, the pattern's axes being the orientation (modulo 90°) that
 *    holds the most leg time; of the two axes, the one with more leg time is
 *    the main one (lines), the other the cross one (ties);
 * 3. it is not a departure or approach leg: counting from the first (and
 *    from the last) aligned leg of the flight, legs more than
 *    max_height_drop_m below the survey height (the time-weighted median
 *    height of the aligned legs) are dropped until one at survey height;
 *    legs between two at survey height are kept whatever their height
 *    (ties flown higher, altitude changes);
 * 4. it is at least min_length_fraction as long as the longest leg of its
 *    direction (a short transit that happens to be parallel).
 *
 * Ids come from where a line lies, not from the order of flight or from
 * how many legs were found before it, so that they are stable under small
 * changes of the detection thresholds (a transit leg found or not does not
 * shift them: it is not a line). The main axis is oriented "forward" within
 * [−67.5°, 112.5°) of north (north for N–S lines, east for E–W, north-east
 * for NE–SW, north-west for NW–SE). Lines are numbered in order of their
 * offset to the right of the forward direction, `L101`, `L102`, …, ties in
 * order of their position along it, `T1`, `T2`, …; legs within 500 m of
 * each other are one line. Pieces of one line flown one after the other (a break of at most
 * max_gap_s) are one pass; a line flown again later gets `.2`, `.3`, … in
 * order of flight (`L103.2`). The ids are the flight's own: a flight of a
 * campaign that flies part of the pattern numbers from its own first line,
 * so a campaign names its lines with a plan (`lines.plan`).
 */
#pragma once

#include <vector>

#include "engine/processing/line_detection.hpp"

namespace strapgrav {

/// Where the aircraft is at each track sample (same indices).
struct TrackPosition {
  double lat_deg;  ///< WGS84 latitude
  double lon_deg;  ///< WGS84 longitude
  double h_m;      ///< ellipsoidal height
};

/// Positions within this distance across the lines are one line, m.
inline constexpr double kSameLinePosition_m = 500.0;

/**
 * @brief The survey lines among the straight and level legs, with their ids,
 *        in order of flight.
 * @param legs      detect_lines(track, config)
 * @param track     velocities at each sample
 * @param positions positions at each sample (same size as track)
 * @param config    the detector's and the classification's parameters
 */
[[nodiscard]] std::vector<DetectedLine> classify_lines(const std::vector<DetectedLine>& legs,
                                                       const std::vector<TrackSample>& track,
                                                       const std::vector<TrackPosition>& positions,
                                                       const LineDetectionConfig& config);

/// Forward azimuth of a line axis (any of its two directions), [−67.5°, 112.5°).
[[nodiscard]] double forward_axis_deg(double track_deg);

/// Mean track of samples [first, last] (circular mean), [0, 360).
[[nodiscard]] double mean_track_deg(const std::vector<TrackSample>& track, std::size_t first, std::size_t last);

}  // namespace strapgrav
