#include "engine/nav/gnss_observation.hpp"

#include "engine/earth/earth.hpp"

namespace strapgrav {

using Eigen::Matrix3d;
using Eigen::Vector3d;

ObservationMatrix3 observation_position(const NavState& nav, const Vector3d& lever_b) {
  ObservationMatrix3 h = ObservationMatrix3::Zero();
  h.block<3, 3>(0, es::kPos).setIdentity();
  h.block<3, 3>(0, es::kAtt) = -earth::skew(nav.q_nb * lever_b);
  return h;
}

ObservationMatrix3 observation_velocity(const NavState& nav, const Vector3d& omega_ib_b,
                                        const Vector3d& lever_b) {
  using earth::skew;
  const Matrix3d c = nav.q_nb.toRotationMatrix();
  const Vector3d u = c * omega_ib_b.cross(lever_b);
  const Vector3d l_n = c * lever_b;
  ObservationMatrix3 h = ObservationMatrix3::Zero();
  h.block<3, 3>(0, es::kVel).setIdentity();
  h.block<3, 3>(0, es::kAtt) = -skew(u) + skew(earth::earth_rate_ned(nav.lat_rad)) * skew(l_n);
  h.block<3, 3>(0, es::kBg) = c * skew(lever_b);
  return h;
}

Vector3d antenna_velocity(const NavState& nav, const Vector3d& omega_ib_b,
                          const Vector3d& lever_b) {
  const Matrix3d c = nav.q_nb.toRotationMatrix();
  return nav.vel_ned_mps + c * omega_ib_b.cross(lever_b) -
         earth::earth_rate_ned(nav.lat_rad).cross(c * lever_b);
}

Vector3d antenna_position_residual(const NavState& nav, const Vector3d& lever_b,
                                   const GnssFix& fix) {
  const Vector3d d = earth::ned_offset({nav.lat_rad, nav.lon_rad, nav.h_m},
                                       {fix.lat_rad, fix.lon_rad, fix.h_m});
  return nav.q_nb * lever_b - d;
}

}  // namespace strapgrav
