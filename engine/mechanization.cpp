#include "engine/mechanization.hpp"

#include <cmath>

namespace strapgrav {

using Eigen::Quaterniond;
using Eigen::Vector3d;

NavState mechanize(const NavState& prev, const ImuSample& prev_imu, const ImuSample& cur,
                   const GravityModel& gravity) {
  const double dt = cur.time_s - prev.time_s;
  const Vector3d& dth = cur.dtheta_rad;
  const Vector3d& dv = cur.dv_mps;

  // --- Velocity -----------------------------------------------------------
  // Rotation and sculling compensation of the specific-force increment
  // (Savage 1998, two-sample form).
  const Vector3d dv_f = dv + 0.5 * dth.cross(dv) +
                        (prev_imu.dtheta_rad.cross(dv) + prev_imu.dv_mps.cross(dth)) / 12.0;

  // First pass at t_{k−1} to extrapolate the midpoint.
  earth::Radii r0 = earth::radii(prev.lat_rad);
  const Vector3d wie0 = earth::earth_rate_ned(prev.lat_rad);
  const Vector3d wen0 = earth::transport_rate_ned(prev.lat_rad, prev.h_m, prev.vel_ned_mps, r0);
  const Eigen::Matrix3d c_nb0 = prev.q_nb.toRotationMatrix();
  const Vector3d g0 = gravity.gravity_ned(prev.lat_rad, prev.lon_rad, prev.h_m);

  Vector3d zeta = (wie0 + wen0) * dt;
  Vector3d dv_fn = c_nb0 * dv_f - 0.5 * zeta.cross(c_nb0 * dv_f);
  Vector3d dv_gc = (g0 - (2.0 * wie0 + wen0).cross(prev.vel_ned_mps)) * dt;
  const Vector3d v_mid = prev.vel_ned_mps + 0.5 * (dv_fn + dv_gc);

  // Midpoint position from the midpoint velocity.
  const double h_mid = prev.h_m - 0.25 * v_mid.z() * dt;
  const double lat_mid = prev.lat_rad + 0.25 * v_mid.x() * dt / (r0.meridian_m + prev.h_m);
  const double lon_mid =
      prev.lon_rad +
      0.25 * v_mid.y() * dt / ((r0.prime_vertical_m + prev.h_m) * std::cos(prev.lat_rad));

  // Second pass at the midpoint.
  const earth::Radii rm = earth::radii(lat_mid);
  const Vector3d wie = earth::earth_rate_ned(lat_mid);
  const Vector3d wen = earth::transport_rate_ned(lat_mid, h_mid, v_mid, rm);
  const Vector3d g = gravity.gravity_ned(lat_mid, lon_mid, h_mid);
  zeta = (wie + wen) * dt;
  dv_fn = c_nb0 * dv_f - 0.5 * zeta.cross(c_nb0 * dv_f);
  dv_gc = (g - (2.0 * wie + wen).cross(v_mid)) * dt;

  NavState next;
  next.time_s = cur.time_s;
  next.vel_ned_mps = prev.vel_ned_mps + dv_fn + dv_gc;

  // --- Position (trapezoidal velocity, radii at the midpoint) ---------------
  const Vector3d v_avg = 0.5 * (prev.vel_ned_mps + next.vel_ned_mps);
  next.h_m = prev.h_m - v_avg.z() * dt;
  const double h_avg = 0.5 * (prev.h_m + next.h_m);
  next.lat_rad = prev.lat_rad + v_avg.x() * dt / (rm.meridian_m + h_avg);
  const double lat_avg = 0.5 * (prev.lat_rad + next.lat_rad);
  const earth::Radii ra = earth::radii(lat_avg);
  next.lon_rad = prev.lon_rad + v_avg.y() * dt / ((ra.prime_vertical_m + h_avg) * std::cos(lat_avg));

  // --- Attitude -------------------------------------------------------------
  // Navigation-frame rotation over the interval from the final midpoint
  // rates, body rotation with the two-sample coning correction.
  const Vector3d wen_avg = earth::transport_rate_ned(lat_avg, h_avg, v_avg, ra);
  const Vector3d wie_avg = earth::earth_rate_ned(lat_avg);
  const Quaterniond q_n = earth::rotation_vector_to_quaternion(-(wie_avg + wen_avg) * dt);
  const Quaterniond q_b =
      earth::rotation_vector_to_quaternion(dth + prev_imu.dtheta_rad.cross(dth) / 12.0);
  next.q_nb = (q_n * prev.q_nb * q_b).normalized();
  return next;
}

const NavState& Strapdown::update(const ImuSample& s) {
  state_ = mechanize(state_, have_prev_ ? prev_ : s, s, gravity_);
  prev_ = s;
  have_prev_ = true;
  return state_;
}

}  // namespace strapgrav
