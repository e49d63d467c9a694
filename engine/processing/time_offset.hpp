/**
 * @file time_offset.hpp
 * @brief The time offset between the IMU and the GNSS recordings, found from
 *        the data (DESIGN.md "Time base"): IMU and GNSS that disagree in time
 *        (UTC where GPS time belongs: 18 s since 2017) give a product
 *        hundreds of mGal wrong with nothing else to show it.
 *
 * Method: the magnitude of the specific force |f| is the one motion signal
 * that both recordings carry without a navigation solution. The IMU measures
 * it directly (|Σ Δv| / Σ Δt, independent of the attitude); the GNSS track
 * gives it as |v̇ⁿ + (2ω_ie + ω_en) × v − γ| (the NED velocity equation,
 * Groves 2013 eq. 5.54, solved for f), with v̇ from the velocities or, for a
 * position-only file, from second differences of the positions. It holds the
 * turns (centripetal acceleration), the speed changes and the vertical
 * accelerations of turbulence, which make its autocorrelation sharp; it is
 * constant when parked. Both are put on a 10-Hz grid, smoothed alike with a
 * zero-phase moving average, and cross-correlated (Pearson, per lag over the
 * common samples): first at 1 Hz over ±max_lag_s, then at 10 Hz around the
 * coarse peak, refined by a parabola through the three best lags. Cost: one
 * pass over the IMU samples and O(n·lags) at 1 Hz, a few ms for an hour.
 *
 * Sign: offset_s is the GNSS time stamp minus the IMU time stamp of the same
 * motion. A GNSS file whose times are 18 s late (t_gnss = t_true + 18) gives
 * +18; `gnss.time_offset_s`, added to the GNSS times on reading, corrects
 * it with −offset_s (a GNSS file in UTC: offset −18, time_offset_s = +18).
 */
#pragma once

#include <string>
#include <vector>

#include "engine/core/types.hpp"

namespace strapgrav {

/// Parameters of estimate_time_offset().
struct TimeOffsetOptions {
  /// Rate of the fine grid, Hz.
  double rate_hz = 10.0;
  /// Largest offset searched, s (±).
  double max_lag_s = 120.0;
  /// Length of the moving average applied to both signals, s: long enough
  /// that a position-only GNSS track's second differences are quiet.
  double smooth_s = 2.0;
  /// Shortest span between the fixes a GNSS acceleration is differenced
  /// over, s (about ±1 s: 2 cm of position noise then gives ~0.05 m/s²).
  double difference_span_s = 1.0;
  /// Longest gap between fixes differenced or interpolated across, s.
  double max_gap_s = 3.0;
  /// Smallest peak correlation an estimate is believed at.
  double min_correlation = 0.5;
  /// Smallest standard deviation of the GNSS |f| (m/s²) that counts as
  /// motion to compare: below it the track is straight, level and calm.
  double min_signal_mps2 = 0.02;
  /// Another correlation maximum outside the main lobe at least this
  /// fraction of the peak makes the estimate ambiguous (periodic motion).
  double max_secondary_ratio = 0.85;
};

/// What estimate_time_offset() found.
struct TimeOffsetEstimate {
  /// True when the data determine the offset (motion, a clear peak).
  bool determinable = false;
  /// GNSS time minus IMU time of the same motion, s (NaN if not determinable).
  double offset_s = kNaN;
  /// Pearson correlation of the two signals at the peak (NaN without one).
  double peak_correlation = kNaN;
  /// Why the offset is not determinable (empty when it is).
  std::string note;
};

/**
 * @brief Estimates the IMU/GNSS time offset from the specific-force
 *        magnitude of both (see the file comment).
 * @param imu  IMU samples, time order (increments over the interval ending at time_s)
 * @param gnss GNSS fixes, time order, with or without velocities
 */
[[nodiscard]] TimeOffsetEstimate estimate_time_offset(const std::vector<ImuSample>& imu,
                                                      const std::vector<GnssFix>& gnss,
                                                      const TimeOffsetOptions& options = {});

/// Largest |offset| processed without a `gnss.time_offset_s`, s (DESIGN.md).
inline constexpr double kMaxTimeOffset_s = 0.5;

/**
 * @brief Refuses a flight whose estimated offset exceeds kMaxTimeOffset_s:
 *        InputError naming the offset, the correlation and the
 *        `gnss.time_offset_s` that corrects it. A not determinable estimate
 *        passes (there is nothing to refuse on).
 * @param e         the estimate on the data as processed
 * @param applied_s the gnss.time_offset_s already applied (for the message)
 */
void check_time_offset(const TimeOffsetEstimate& e, double applied_s);

}  // namespace strapgrav
