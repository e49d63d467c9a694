#include "engine/earth/gravity_model.hpp"

#include <cmath>

namespace strapgrav {

void NormalGravityModel::expand(double lat_rad, double h_m) const {
  // 3×3 stencil of exact values at ±box: central differences give the exact
  // Taylor coefficients of a quadratic; the cubic remainder is the bound.
  Eigen::Vector2d v[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d g = earth::normal_gravity_ned(lat_rad + (i - 1) * kBoxLat_rad,
                                                          h_m + (j - 1) * kBoxH_m);
      v[i][j] = {g.x(), g.z()};
    }
  c0_ = v[1][1];
  c_lat_ = 0.5 * (v[2][1] - v[0][1]);
  c_h_ = 0.5 * (v[1][2] - v[1][0]);
  c_ll_ = v[2][1] - 2.0 * v[1][1] + v[0][1];
  c_hh_ = v[1][2] - 2.0 * v[1][1] + v[1][0];
  c_lh_ = 0.25 * (v[2][2] - v[2][0] - v[0][2] + v[0][0]);
  lat0_ = lat_rad;
  h0_ = h_m;
  valid_ = true;
}

Eigen::Vector3d NormalGravityModel::gravity_ned(double lat_rad, double /*lon_rad*/, double h_m) const {
  double x = (lat_rad - lat0_) / kBoxLat_rad;
  double y = (h_m - h0_) / kBoxH_m;
  if (!valid_ || std::abs(x) > 1.0 || std::abs(y) > 1.0) {
    expand(lat_rad, h_m);
    x = 0.0;
    y = 0.0;
  }
  const Eigen::Vector2d g =
      c0_ + c_lat_ * x + c_h_ * y + 0.5 * c_ll_ * (x * x) + c_lh_ * (x * y) + 0.5 * c_hh_ * (y * y);
  return {g.x(), 0.0, g.y()};
}

}  // namespace strapgrav
