/**
 * @file hold_attitude.hpp
 * @brief The attitude of a pose-log hold as the rotation the look-up-table
 *        calibration applies to the navigation-frame gravity and earth rate.
 */
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/calibration/pose_log.hpp"
#include "engine/earth/earth.hpp"

namespace strapgrav::detail {

/// C_n^b of a hold: the transpose of C_b^n from its roll, pitch and yaw.
inline Eigen::Matrix3d c_bn_of(const LabHold& h) {
  return earth::euler_to_quaternion(h.euler_rad[0], h.euler_rad[1], h.euler_rad[2]).toRotationMatrix().transpose();
}

}  // namespace strapgrav::detail
