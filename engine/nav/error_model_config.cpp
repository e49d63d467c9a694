#include "engine/nav/error_model_config.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace strapgrav {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("error model: " + what);
}

void validate_bias(const BiasModel& b, const std::string& name) {
  require(std::isfinite(b.sigma) && b.sigma >= 0.0, name + ".sigma must be finite and >= 0");
  require(b.correlation_time_s > 0.0 && !std::isnan(b.correlation_time_s),
          name + ".correlation_time_s must be > 0 (infinity: random constant)");
  require(std::isfinite(b.random_walk) && b.random_walk >= 0.0,
          name + ".random_walk must be finite and >= 0");
}

}  // namespace

void ErrorModelConfig::validate() const {
  require(std::isfinite(sensor.vrw_mps_per_sqrts) && sensor.vrw_mps_per_sqrts >= 0.0,
          "sensor.vrw must be finite and >= 0");
  require(std::isfinite(sensor.arw_rad_per_sqrts) && sensor.arw_rad_per_sqrts >= 0.0,
          "sensor.arw must be finite and >= 0");
  validate_bias(sensor.accel_bias, "sensor.accel_bias");
  validate_bias(sensor.gyro_bias, "sensor.gyro_bias");
  for (int i = 0; i < 3; ++i) {
    require(std::isfinite(gravity.sigma_mps2(i)) && gravity.sigma_mps2(i) >= 0.0,
            "gravity.sigma must be finite and >= 0");
    require(std::isfinite(gravity.correlation_distance_m(i)) &&
                gravity.correlation_distance_m(i) > 0.0,
            "gravity.correlation_distance_m must be finite and > 0");
    require(std::isfinite(gravity.correlation_time_s(i)) && gravity.correlation_time_s(i) > 0.0,
            "gravity.correlation_time_s must be finite and > 0");
    require(std::isfinite(gravity.near_ground_band_m) && gravity.near_ground_band_m >= 0.0,
            "gravity.near_ground_band_m must be finite and >= 0");
    require(std::isfinite(gravity.near_ground_correlation_m) && gravity.near_ground_correlation_m > 0.0,
            "gravity.near_ground_correlation_m must be finite and > 0");
  }
}

}  // namespace strapgrav
