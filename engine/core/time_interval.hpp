/**
 * @file time_interval.hpp
 * @brief A closed interval of time: static periods, parked periods, excluded
 *        spans. The one definition the engine uses for "from t0 to t1".
 */
#pragma once

namespace strapgrav {

/// A closed time interval [t0_s, t1_s], GPS seconds.
struct TimeInterval {
  double t0_s = 0.0;  ///< start, s
  double t1_s = 0.0;  ///< end, s
  /// True when t lies in the closed interval.
  [[nodiscard]] bool contains(double t) const { return t >= t0_s && t <= t1_s; }
  /// Length, s.
  [[nodiscard]] double duration_s() const { return t1_s - t0_s; }
  /// Mid-time, s.
  [[nodiscard]] double mid_s() const { return 0.5 * (t0_s + t1_s); }
};

}  // namespace strapgrav
