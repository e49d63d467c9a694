#include "engine/estimation/detail/estimated_gravity_model.hpp"

namespace strapgrav {

Eigen::Vector3d detail::EstimatedGravityModel::gravity_ned(double lat_rad, double lon_rad,
                                                           double h_m) const {
  const Eigen::Vector3d g = normal_.gravity_ned(lat_rad, lon_rad, h_m) + disturbance;
  return known == nullptr ? g : g + known->disturbance_ned(lat_rad, lon_rad, h_m);
}

}  // namespace strapgrav
