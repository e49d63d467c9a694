/**
 * @file line_detection.hpp
 * @brief Automatic detection of survey lines: straight and level segments of
 *        the navigation solution, with ids in order of flight.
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
};

/// A sample of the trajectory the detector looks at.
struct TrackSample {
  double time_s;   ///< GPS s
  double vn_mps;   ///< north velocity
  double ve_mps;   ///< east velocity
  double vd_mps;   ///< down velocity
};

/// One detected line.
struct DetectedLine {
  std::string id;        ///< "L1", "L2", … in order of flight
  std::size_t first;     ///< index of the first sample
  std::size_t last;      ///< index of the last sample (inclusive)
  double track_deg;      ///< mean track, [0, 360)
};

/// Detects the lines of a regularly sampled trajectory (spacing ≥ 0.01 s).
[[nodiscard]] std::vector<DetectedLine> detect_lines(const std::vector<TrackSample>& samples,
                                                     const LineDetectionConfig& config);

}  // namespace strapgrav
