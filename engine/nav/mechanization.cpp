#include "engine/nav/mechanization.hpp"

#include <cmath>

namespace strapgrav {

using Eigen::Quaterniond;
using Eigen::Vector3d;

void MechanizationCache::evaluate(double lat_rad, double lon_rad, double h_m,
                                  const Eigen::Vector3d& v, const GravityModel& gravity) {
  const earth::LatitudeSinCos lat(lat_rad);
  radii = earth::radii(lat);
  cos_lat = lat.cos_lat;
  w_ie = earth::earth_rate_ned(lat);
  w_en = earth::transport_rate_ned(lat, h_m, v, radii);
  g = gravity.gravity_ned(lat_rad, lon_rad, h_m);
  valid = true;
}

NavState mechanize(const NavState& prev, const ImuSample& prev_imu, const ImuSample& cur,
                   const GravityModel& gravity, MechanizationCache& cache) {
  const double dt = cur.time_s - prev.time_s;
  const Vector3d& dth = cur.dtheta_rad;
  const Vector3d& dv = cur.dv_mps;

  // Rotation and sculling compensation of the specific-force increment
  // (Savage 1998, two-sample form).
  const Vector3d dv_f = dv + 0.5 * dth.cross(dv) +
                        (prev_imu.dtheta_rad.cross(dv) + prev_imu.dv_mps.cross(dth)) / 12.0;
  const Eigen::Matrix3d c_nb0 = prev.q_nb.toRotationMatrix();
  const Vector3d dv_b_in_n = c_nb0 * dv_f;

  // Extrapolate the midpoint with the rates of the previous interval's
  // midpoint (they differ from those at t_{k−1} by O(Δt), which enters v_mid
  // only through the small Coriolis and rotation terms: O(Δt²) overall).
  if (!cache.valid) cache.evaluate(prev.lat_rad, prev.lon_rad, prev.h_m, prev.vel_ned_mps, gravity);
  Vector3d zeta = (cache.w_ie + cache.w_en) * dt;
  Vector3d dv_fn = dv_b_in_n - 0.5 * zeta.cross(dv_b_in_n);
  Vector3d dv_gc = (cache.g - (2.0 * cache.w_ie + cache.w_en).cross(prev.vel_ned_mps)) * dt;
  const Vector3d v_mid = prev.vel_ned_mps + 0.5 * (dv_fn + dv_gc);
  const double h_mid = prev.h_m - 0.25 * (v_mid.z() + prev.vel_ned_mps.z()) * dt;
  const double lat_mid = prev.lat_rad + 0.25 * (v_mid.x() + prev.vel_ned_mps.x()) * dt /
                                            (cache.radii.meridian_m + prev.h_m);
  const double lon_mid = prev.lon_rad + 0.25 * (v_mid.y() + prev.vel_ned_mps.y()) * dt /
                                            ((cache.radii.prime_vertical_m + prev.h_m) * cache.cos_lat);

  // Rates and gravity at the midpoint of this interval.
  cache.evaluate(lat_mid, lon_mid, h_mid, v_mid, gravity);
  const Vector3d w_in = cache.w_ie + cache.w_en;
  zeta = w_in * dt;
  dv_fn = dv_b_in_n - 0.5 * zeta.cross(dv_b_in_n);
  dv_gc = (cache.g - (2.0 * cache.w_ie + cache.w_en).cross(v_mid)) * dt;

  NavState next;
  next.time_s = cur.time_s;
  next.vel_ned_mps = prev.vel_ned_mps + dv_fn + dv_gc;

  // Position: trapezoidal velocity, radii at the midpoint.
  const Vector3d v_avg = 0.5 * (prev.vel_ned_mps + next.vel_ned_mps);
  next.h_m = prev.h_m - v_avg.z() * dt;
  next.lat_rad = prev.lat_rad + v_avg.x() * dt / (cache.radii.meridian_m + h_mid);
  next.lon_rad =
      prev.lon_rad + v_avg.y() * dt / ((cache.radii.prime_vertical_m + h_mid) * cache.cos_lat);

  // Attitude: navigation-frame rotation over the interval, body rotation with
  // the two-sample coning correction.
  const Quaterniond q_n = earth::rotation_vector_to_quaternion(-zeta);
  const Quaterniond q_b =
      earth::rotation_vector_to_quaternion(dth + prev_imu.dtheta_rad.cross(dth) / 12.0);
  next.q_nb = (q_n * prev.q_nb * q_b).normalized();
  return next;
}

NavState mechanize(const NavState& prev, const ImuSample& prev_imu, const ImuSample& cur,
                   const GravityModel& gravity) {
  MechanizationCache cache;
  return mechanize(prev, prev_imu, cur, gravity, cache);
}

const NavState& Strapdown::update(const ImuSample& s) {
  state_ = mechanize(state_, have_prev_ ? prev_ : s, s, gravity_, cache_);
  prev_ = s;
  have_prev_ = true;
  return state_;
}

void Strapdown::set_state(const NavState& s) {
  state_ = s;
  cache_.valid = false;
}

}  // namespace strapgrav
