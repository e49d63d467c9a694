/**
 * @file line_detection.hpp
 * @brief The straight and level legs of the navigation solution: the
 *        candidates from which the survey lines are chosen (automatically,
 *        line_classification.hpp, or along a crew's plan,
 *        line_plan_matching.hpp).
 *
 * A sample is "on a line" when the ground speed exceeds min_speed_mps, the
 * track rate (over a centred window of window_s) stays below
 * max_track_rate_deg_s and the vertical speed (same window) below
 * max_vertical_speed_mps. Runs of such samples shorter than min_duration_s
 * are dropped; each kept run is trimmed by trim_s at both ends (the capture
 * of the line after a turn) and must keep its track within max_track_dev_deg
 * of its mean track.
 */
#pragma once

#include <string>
#include <vector>

namespace strapgrav {

/// Parameters of the line detector (config key "lines").
struct LineDetectionConfig {
  double min_speed_mps = 30.0;          ///< slower = ground or turn
  double max_track_rate_deg_s = 0.3;    ///< straight
  double max_vertical_speed_mps = 2.0;  ///< level (mean over the window)
  double window_s = 40.0;               ///< smoothing window of the rates
  double min_duration_s = 120.0;        ///< shortest line kept
  double trim_s = 10.0;                 ///< trimmed at both ends
  double max_track_dev_deg = 5.0;       ///< deviation from the line's mean track
  // Which legs are survey lines (line_classification.hpp, no plan):
  double max_axis_dev_deg = 3.0;        ///< a leg's mean track from the pattern's main or cross axis
  double max_height_drop_m = 300.0;     ///< first/last legs this far below the survey height: departure/approach
  double min_length_fraction = 0.3;     ///< shortest leg of a direction, as a fraction of its longest
  double max_gap_s = 60.0;              ///< pieces of one line this close in time are one pass
};

/// A sample of the trajectory the detector looks at.
struct TrackSample {
  double time_s;   ///< GPS s
  double vn_mps;   ///< north velocity
  double ve_mps;   ///< east velocity
  double vd_mps;   ///< down velocity
};

/// One detected leg or line.
struct DetectedLine {
  std::string id;        ///< the candidate legs: "L1", "L2", … in order of flight; lines: their ids
  std::size_t first;     ///< index of the first sample
  std::size_t last;      ///< index of the last sample (inclusive)
  double track_deg;      ///< mean track, [0, 360)
  double coverage = -1.0;  ///< with a plan: fraction of the planned line flown; −1 without
};

/// The track angle of each sample (atan2(ve, vn)), unwrapped, rad.
[[nodiscard]] std::vector<double> unwrapped_track_rad(const std::vector<TrackSample>& samples);

/// Per sample: fast, straight and level by the config's speed, track-rate
/// and vertical-speed tests (over the centred window), 1, else 0.
[[nodiscard]] std::vector<char> straight_level_samples(const std::vector<TrackSample>& samples,
                                                       const LineDetectionConfig& config);

/// The straight and level legs of a regularly sampled trajectory (spacing ≥ 0.01 s).
[[nodiscard]] std::vector<DetectedLine> detect_lines(const std::vector<TrackSample>& samples,
                                                     const LineDetectionConfig& config);

}  // namespace strapgrav
