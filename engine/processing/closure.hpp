/**
 * @file closure.hpp
 * @brief The errors of closure of one flight (closure.json): the smoothed
 *        δg_D over the pre- and the post-flight parked periods against the
 *        reference gravity of the parking position, their change and the
 *        drift it implies.
 */
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/core/time_interval.hpp"
#include "engine/core/types.hpp"
#include "engine/processing/reference_gravity.hpp"
#include "engine/processing/smoothed_epoch.hpp"

namespace strapgrav {

/// The static estimate at one parking period.
struct StaticEstimate {
  double t0_s = 0, t1_s = 0;   ///< the period
  double estimate_mgal = 0;    ///< mean smoothed δg_down over the period
  double reference_mgal = 0;   ///< reference δg_down for the position
  double dgd_mgal = 0;         ///< estimate − reference
  double lat_deg = kNaN, lon_deg = kNaN;  ///< mean position over the period
};

/// Errors of closure (closure.json).
struct Closure {
  bool valid = false;          ///< both periods and references available
  StaticEstimate pre, post;    ///< the two parking periods
  double closure_mgal = 0;     ///< post − pre
  double duration_h = 0;       ///< between the mid-times of the two periods
  double drift_mgal_per_h = 0; ///< closure / duration
  /// No reference gravity, but both periods at one parking position (within
  /// 1 km): the closure is the change of the estimate itself (the unknown
  /// reference cancels) and pre/post dgd_mgal stay NaN.
  bool relative = false;
  double sensor_temp_min_c = kNaN, sensor_temp_max_c = kNaN;  ///< over the flight
  std::string note;            ///< why not valid
};

/**
 * @brief The errors of closure from the first and the last static period:
 *        the mean δg_D of the epochs in each against the reference within
 *        1 km of its mean position (reference_for), closure = post − pre,
 *        drift = closure over the time between the mid-times; without a
 *        reference, but both periods at one parking position, the relative
 *        closure. Also the sensor temperature range over the epochs.
 * @param epochs  smoothed epochs in time order (as the product uses them)
 * @param statics parked periods
 * @param refs    reference gravity at the parking positions
 */
[[nodiscard]] Closure compute_closure(const std::vector<SmoothedEpoch>& epochs,
                                      const std::vector<TimeInterval>& statics,
                                      const std::vector<ReferenceGravity>& refs);

/// closure.json content.
[[nodiscard]] nlohmann::json to_json(const Closure& c);

}  // namespace strapgrav
