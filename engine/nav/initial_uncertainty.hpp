/**
 * @file initial_uncertainty.hpp
 * @brief The a-priori error covariance at the start of a filter run: σ of
 *        the navigation states, the bias and gravity processes' own.
 */
#pragma once

#include <Eigen/Core>

#include "engine/nav/error_model_config.hpp"
#include "engine/nav/error_state.hpp"

namespace strapgrav {

/**
 * @brief A-priori 1-σ of the navigation states at the start of a filter run.
 */
struct InitialUncertainty {
  Eigen::Vector3d position_ned_m{1.0, 1.0, 2.0};        ///< δr σ
  Eigen::Vector3d velocity_ned_mps{0.1, 0.1, 0.1};      ///< δv σ
  Eigen::Vector3d attitude_ned_rad{1e-3, 1e-3, 1e-2};   ///< ψ σ
};

/**
 * @brief Initial covariance: diagonal for the navigation states and biases,
 *        the stationary GM3 covariance σ²·[[1,0,−1/3],[0,1/3,0],[−1/3,0,1]]
 *        per gravity axis (σ² on x1 alone for a random constant); zero rows
 *        and columns for inactive states.
 */
[[nodiscard]] ErrorMatrix initial_covariance(const InitialUncertainty& initial,
                                             const ErrorModelConfig& config);

}  // namespace strapgrav
