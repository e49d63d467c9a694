/**
 * @file interval_mean.hpp
 * @brief The mean of one quantity of the smoothed epochs over a time
 *        interval, as the σ terms and the held product take their reference
 *        values over a static period: the sensor temperature
 *        (held_bias_variance.cpp), the body-frame horizontal specific force
 *        (cross_coupling_variance.cpp), the vertical accelerometer bias
 *        (gravity_product.cpp hold_vertical_bias).
 */
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

#include "engine/core/time_interval.hpp"
#include "engine/core/types.hpp"
#include "engine/processing/smoothed_epoch.hpp"

namespace strapgrav {

/**
 * @brief Mean of value(i) over the epochs i whose time lies in `iv`,
 *        summed in epoch order; values that are not finite are left out
 *        (a temperature the IMU did not record).
 * @param epochs the smoothed epochs, in time order
 * @param iv the interval (closed)
 * @param value the quantity of epoch i (its index into `epochs`)
 * @return the mean, or NaN when no epoch of `iv` has a finite value
 */
template <class Value>
[[nodiscard]] double interval_mean(const std::vector<SmoothedEpoch>& epochs, const TimeInterval& iv, Value&& value) {
  double sum = 0.0;
  long n = 0;
  for (std::size_t i = 0; i < epochs.size(); ++i) {
    if (!iv.contains(epochs[i].nav.time_s)) continue;
    const double v = value(i);
    if (!std::isfinite(v)) continue;
    sum += v;
    ++n;
  }
  return n > 0 ? sum / static_cast<double>(n) : kNaN;
}

}  // namespace strapgrav
