/**
 * @file elementary_rotations.hpp
 * @brief Right-handed elementary rotation matrices R_x, R_y, R_z (the
 *        turntable axes of the lab simulator: C_b^n = R_z(α_T)·R_x(a)·R_y(b)).
 */
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace strapgrav::detail {

/// R_x(a): rotation by a about x, rad.
inline Eigen::Matrix3d rot_x(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d m;
  m << 1, 0, 0, 0, c, -s, 0, s, c;
  return m;
}

/// R_y(b): rotation by b about y, rad.
inline Eigen::Matrix3d rot_y(double b) {
  const double c = std::cos(b), s = std::sin(b);
  Eigen::Matrix3d m;
  m << c, 0, s, 0, 1, 0, -s, 0, c;
  return m;
}

/// R_z(z): rotation by z about z, rad.
inline Eigen::Matrix3d rot_z(double z) {
  const double c = std::cos(z), s = std::sin(z);
  Eigen::Matrix3d m;
  m << c, -s, 0, s, c, 0, 0, 0, 1;
  return m;
}

}  // namespace strapgrav::detail
