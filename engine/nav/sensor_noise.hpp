/**
 * @file sensor_noise.hpp
 * @brief The IMU noise model of the error-state filter: white noise and the
 *        bias processes of the accelerometer and gyro triads.
 *
 * Biases: first-order Gauss–Markov plus random walk per axis,
 * ḃ = −b/τ + w, q = 2σ²/τ + q_rw (τ = ∞: random constant plus random walk).
 *
 * The numbers of a sensor come from its profile (engine/sensors/
 * imu_error_model.hpp, the one definition of "navigation grade" and the
 * others); nav/ cannot see sensors/, so the conversion profile → SensorNoise
 * is processing's (processing_config.hpp, filter_sensor_noise). A
 * default-constructed SensorNoise is noise-free.
 */
#pragma once

#include <limits>

namespace strapgrav {

/**
 * @brief One sensor triad's bias process per axis: first-order Gauss–Markov
 *        with σ and τ, plus a random walk.
 */
struct BiasModel {
  /// Steady-state (for τ = ∞: a-priori) 1-σ of the bias, unit of the bias.
  double sigma = 0.0;
  /// Correlation time τ, s; infinity: no decay (random constant).
  double correlation_time_s = std::numeric_limits<double>::infinity();
  /// Random-walk density, unit of the bias per √s.
  double random_walk = 0.0;
};

/**
 * @brief Sensor noise model (per axis, identical for the three axes).
 */
struct SensorNoise {
  /// Accelerometer white noise (velocity random walk), m/s/√s = m/s²/√Hz.
  double vrw_mps_per_sqrts = 0.0;
  /// Gyro white noise (angle random walk), rad/√s.
  double arw_rad_per_sqrts = 0.0;
  /// Accelerometer bias process, m/s².
  BiasModel accel_bias{};
  /// Gyro bias process, rad/s.
  BiasModel gyro_bias{};
};

}  // namespace strapgrav
