/**
 * @file smoothed_epoch.hpp
 * @brief One epoch of the smoother's output, as the products (gravity
 *        product, closure) are built from it.
 */
#pragma once

#include <Eigen/Core>

#include "engine/core/types.hpp"

namespace strapgrav {

/// One smoothed epoch, as the product is built from it.
struct SmoothedEpoch {
  NavState nav;                                         ///< smoothed navigation state
  Eigen::Vector3d dg_mps2 = Eigen::Vector3d::Zero();     ///< smoothed δg N, E, D
  Eigen::Vector3d sdg_mps2 = Eigen::Vector3d::Zero();    ///< its 1-σ
  Eigen::Vector3d accel_bias_mps2 = Eigen::Vector3d::Zero();  ///< smoothed b_a
  double temp_c = kNaN;                                 ///< sensor temperature (NaN if unknown)
};

}  // namespace strapgrav
