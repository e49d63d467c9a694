/**
 * @file nav_check.hpp
 * @brief Free-inertial navigation check: mechanize IMU samples from a true
 *        initial state and compare with the truth (position NED m, velocity
 *        NED m/s, attitude error angles rad). Validates the simulator and the
 *        mechanization against each other on error-free data.
 */
#pragma once

#include <vector>

#include "engine/earth/gravity_model.hpp"
#include "engine/core/types.hpp"

namespace strapgrav {

/// Navigation errors (estimate − truth) at one epoch.
struct NavErrors {
  double time_s = 0;                                    ///< epoch
  Eigen::Vector3d pos_ned_m = Eigen::Vector3d::Zero();   ///< position error, NED
  Eigen::Vector3d vel_ned_mps = Eigen::Vector3d::Zero(); ///< velocity error, NED
  Eigen::Vector3d att_rad = Eigen::Vector3d::Zero();     ///< attitude error (NED rotation vector)
};

/// Result of a navigation check.
struct NavCheckResult {
  double duration_s = 0;   ///< mechanized span
  long epochs = 0;         ///< IMU samples mechanized
  long compared = 0;       ///< truth epochs compared
  NavErrors final;         ///< errors at the last compared epoch
  NavErrors max_abs;       ///< largest absolute error per component over the span
};

/// Errors of `est` relative to `truth` (same epoch).
[[nodiscard]] NavErrors navigation_errors(const NavState& est, const NavState& truth);

/**
 * @brief Mechanizes `imu` from `initial` and compares with `truth` wherever a
 *        truth epoch coincides (within 1 µs) with an IMU epoch.
 * @param initial state at the start of imu[0]'s interval
 * @param imu     samples in time order
 * @param truth   truth states in time order
 */
[[nodiscard]] NavCheckResult check_navigation(const NavState& initial,
                                              const std::vector<ImuSample>& imu,
                                              const std::vector<NavState>& truth,
                                              const GravityModel& gravity);

}  // namespace strapgrav
