#include "engine/nav/error_state.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/earth/earth.hpp"

namespace strapgrav {

AuxVector AuxiliaryState::to_vector() const {
  AuxVector v;
  v << accel_bias_mps2, gyro_bias_radps, gravity;
  return v;
}

AuxiliaryState AuxiliaryState::from_vector(const AuxVector& v) {
  AuxiliaryState a;
  a.accel_bias_mps2 = v.segment<3>(0);
  a.gyro_bias_radps = v.segment<3>(3);
  a.gravity = v.segment<9>(6);
  return a;
}

void apply_correction(const ErrorVector& dx, NavState& nav, AuxiliaryState& aux) {
  if (!dx.allFinite())
    throw std::invalid_argument("apply_correction: non-finite error state at t = " +
                                std::to_string(nav.time_s));
  const earth::Radii r = earth::radii(nav.lat_rad);
  const double rm = r.meridian_m + nav.h_m;
  const double rn = r.prime_vertical_m + nav.h_m;
  nav.lon_rad -= dx(es::kPos + 1) / (rn * std::cos(nav.lat_rad));
  nav.lat_rad -= dx(es::kPos) / rm;
  nav.h_m += dx(es::kPos + 2);
  nav.vel_ned_mps -= dx.segment<3>(es::kVel);
  nav.q_nb = (earth::rotation_vector_to_quaternion(-dx.segment<3>(es::kAtt)) * nav.q_nb)
                 .normalized();
  aux.accel_bias_mps2 -= dx.segment<3>(es::kBa);
  aux.gyro_bias_radps -= dx.segment<3>(es::kBg);
  aux.gravity -= dx.segment<9>(es::kDg);
}

void add_error(const ErrorVector& dx, NavState& nav, AuxiliaryState& aux) {
  const earth::Radii r = earth::radii(nav.lat_rad);
  const double rm = r.meridian_m + nav.h_m;
  const double rn = r.prime_vertical_m + nav.h_m;
  nav.lon_rad += dx(es::kPos + 1) / (rn * std::cos(nav.lat_rad));
  nav.lat_rad += dx(es::kPos) / rm;
  nav.h_m -= dx(es::kPos + 2);
  nav.vel_ned_mps += dx.segment<3>(es::kVel);
  nav.q_nb = (earth::rotation_vector_to_quaternion(dx.segment<3>(es::kAtt)) * nav.q_nb)
                 .normalized();
  aux.accel_bias_mps2 += dx.segment<3>(es::kBa);
  aux.gyro_bias_radps += dx.segment<3>(es::kBg);
  aux.gravity += dx.segment<9>(es::kDg);
}

NavErrorVector navigation_error(const NavState& est, const NavState& truth) {
  const earth::Radii r = earth::radii(truth.lat_rad);
  double dlon = est.lon_rad - truth.lon_rad;
  dlon = std::remainder(dlon, 2.0 * M_PI);
  NavErrorVector e;
  e(0) = (r.meridian_m + truth.h_m) * (est.lat_rad - truth.lat_rad);
  e(1) = (r.prime_vertical_m + truth.h_m) * std::cos(truth.lat_rad) * dlon;
  e(2) = -(est.h_m - truth.h_m);
  e.segment<3>(3) = est.vel_ned_mps - truth.vel_ned_mps;
  e.segment<3>(6) = earth::quaternion_to_rotation_vector(est.q_nb * truth.q_nb.conjugate());
  return e;
}

}  // namespace strapgrav
