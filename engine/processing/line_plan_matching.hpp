/**
 * @file line_plan_matching.hpp
 * @brief The survey lines along a crew's plan (config `lines.plan`,
 *        formats/line_plan.hpp): the ids are the plan's names (issue 14).
 *
 * End points (CSV or GeoJSON): a planned line is the geodesic between its
 * ends. A sample is on it when the aircraft is straight and level (the
 * detector's speed, track-rate and vertical-speed tests,
 * straight_level_samples), within max_cross_track_m of the line, between
 * its ends (so the run-in and run-out are not the line) and its track within
 * max_heading_dev_deg of the line's direction, either way. A sample near two
 * planned lines goes to the nearer. Runs of such samples separated by at
 * most lines.max_gap_s are one pass (the samples between belong to it); a
 * pass is kept when it covers min_coverage of the line's length. Positions
 * are compared in a local tangent plane at the line's middle (GeographicLib
 * LocalCartesian, heights set to 0): a geodesic through the tangent point is
 * straight there, and a 100-km line stays within a metre of the exact
 * cross-track distance.
 *
 * Time windows: the samples within [start_s, end_s] are the line, as the
 * crew says (no straightness test); kept when min_coverage of the window
 * lies within the product.
 *
 * A line flown more than once: NAME, then NAME.2, NAME.3 in order of
 * flight. Planned lines without a kept pass are reported as not flown.
 */
#pragma once

#include <string>
#include <vector>

#include "engine/formats/line_plan.hpp"
#include "engine/processing/line_classification.hpp"
#include "engine/processing/line_detection.hpp"

namespace strapgrav {

/// The plan and its tolerances (config keys lines.plan, lines.plan_*).
struct LinePlanConfig {
  std::string path;                  ///< the plan file as read (resolved); empty: no plan
  LinePlan plan;                     ///< its lines
  double max_cross_track_m = 200.0;  ///< lines.plan_max_cross_track_m
  double max_heading_dev_deg = 10.0; ///< lines.plan_max_heading_dev_deg
  double min_coverage = 0.25;        ///< lines.plan_min_coverage, fraction of the planned length (or window)
  /// True when a plan is given.
  [[nodiscard]] bool enabled() const { return !plan.lines.empty(); }
};

/// The lines found along a plan.
struct PlanMatch {
  std::vector<DetectedLine> lines;     ///< in order of flight, ids from the plan
  std::vector<std::string> not_flown;  ///< planned lines without a pass, in the plan's order
};

/**
 * @brief Finds the plan's lines in the flight.
 * @param plan      the plan and tolerances (enabled())
 * @param track     velocities at each sample (regular spacing)
 * @param positions positions at each sample
 * @param detection the straight-and-level tests and max_gap_s
 */
[[nodiscard]] PlanMatch match_line_plan(const LinePlanConfig& plan, const std::vector<TrackSample>& track,
                                        const std::vector<TrackPosition>& positions,
                                        const LineDetectionConfig& detection);

/**
 * @brief Refuses a GeoJSON planned line whose inner vertices stray more than
 *        max_cross_track_m from the geodesic between its ends (a survey line
 *        is straight; the matching follows its ends).
 * @throws InputError naming the feature and vertex
 */
void check_line_plan_geometry(const LinePlan& plan, double max_cross_track_m);

}  // namespace strapgrav
