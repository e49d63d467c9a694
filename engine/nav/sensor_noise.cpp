#include "engine/nav/sensor_noise.hpp"

#include "engine/core/units.hpp"

namespace strapgrav {

namespace {

/// Seconds per hour.
constexpr double kHour_s = 3600.0;

}  // namespace

SensorNoise SensorNoise::navigation_grade() {
  SensorNoise n;
  n.vrw_mps_per_sqrts = 8.0 * kMicroG_mps2;                 // 8 µg/√Hz
  n.arw_rad_per_sqrts = 0.0018 * kDeg_rad / 60.0;           // 0.0018 °/√h
  n.accel_bias.sigma = 10.0 * kMicroG_mps2;                 // 10 µg
  n.accel_bias.random_walk = 1.0 * kMicroG_mps2 / 60.0;     // 1 µg/√h
  n.gyro_bias.sigma = 0.003 * kDeg_rad / kHour_s;           // 0.003 °/h
  return n;
}

}  // namespace strapgrav
