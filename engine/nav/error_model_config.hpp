/**
 * @file error_model_config.hpp
 * @brief ErrorModelConfig: everything the 24-state error model depends on
 *        besides the trajectory (the kind of dynamics, the active states,
 *        the sensor noise, the gravity process).
 */
#pragma once

#include "engine/nav/error_state_layout.hpp"
#include "engine/nav/gravity_process.hpp"
#include "engine/nav/sensor_noise.hpp"

namespace strapgrav {

/// Which local-level error model to build.
enum class ErrorModelKind {
  kSimplified,  ///< no Earth rate, no transport rate, no gravity gradient
  kFull,        ///< full local-level model (Earth rate, transport rate, Γ)
};

/**
 * @brief Everything the error model depends on besides the trajectory.
 */
struct ErrorModelConfig {
  /// Simplified or full local-level dynamics.
  ErrorModelKind kind = ErrorModelKind::kFull;
  /// Active states.
  StateSelection states{};
  /// Sensor noise and bias processes. Noise-free by default (what the
  /// observability study needs: F and H do not depend on the noise); a
  /// filter takes its sensor's from the IMU profile (sensor_noise.hpp).
  SensorNoise sensor{};
  /// Gravity-disturbance process.
  GravityProcessModel gravity{};

  /// Throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

}  // namespace strapgrav
