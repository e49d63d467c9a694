/**
 * @file filter_epoch.hpp
 * @brief One output epoch of the gravity filter or its smoother: the
 *        navigation state, the biases and gravity estimates with their σ.
 */
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "engine/core/types.hpp"
#include "engine/nav/error_state.hpp"

namespace strapgrav {

/**
 * @brief One output epoch of the filter or the smoother.
 */
struct FilterEpoch {
  double time_s = 0.0;                              ///< GPS s
  NavState nav{};                                   ///< navigation state of the IMU point
  AuxiliaryState aux{};                             ///< biases and gravity process; δg = aux.gravity_disturbance()
  ErrorVector sigma = ErrorVector::Zero();          ///< 1-σ of every error state (smoothed or filtered)
  ErrorVector sigma_filtered = ErrorVector::Zero(); ///< forward-filter 1-σ (P⁺)
  Eigen::Vector3d gravity_filtered_mps2 = Eigen::Vector3d::Zero();  ///< forward-filter δĝ
  /// Smoothed cross-covariance Cov(δg_k, δg_{k+1}) of the δg N, E, D errors
  /// with the next stored epoch, (m/s²)² (zero at the last epoch and for
  /// filtered output): with σ it gives the correlation of consecutive
  /// errors, which a low-pass of the product needs for its σ.
  Eigen::Matrix3d gravity_lag_covariance = Eigen::Matrix3d::Zero();
  std::uint8_t measurements = 0;                    ///< MeasurementKind bits applied at the epoch
};

}  // namespace strapgrav
