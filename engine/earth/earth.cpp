#include "engine/earth/earth.hpp"

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/NormalGravity.hpp>
#include <algorithm>
#include <cmath>

namespace strapgrav::earth {

namespace {

/// The radii from s = sin φ.
Radii radii_of_sin(double s) {
  const double w2 = 1.0 - kE2 * s * s;
  const double w = std::sqrt(w2);
  const double n = kA_m / w;
  return {n * (1.0 - kE2) / w2, n};
}

}  // namespace

Radii radii(double lat_rad) { return radii_of_sin(std::sin(lat_rad)); }

Radii radii(const LatitudeSinCos& lat) { return radii_of_sin(lat.sin_lat); }

Eigen::Vector3d transport_rate_ned_tan(double tan_lat, double h_m, const Eigen::Vector3d& v,
                                       const Radii& r) {
  const double rn = r.prime_vertical_m + h_m;
  return {v.y() / rn, -v.x() / (r.meridian_m + h_m), -v.y() * tan_lat / rn};
}

Eigen::Vector3d transport_rate_ned(double lat_rad, double h_m,
                                   const Eigen::Vector3d& v, const Radii& r) {
  return transport_rate_ned_tan(std::tan(lat_rad), h_m, v, r);
}

Eigen::Vector3d transport_rate_ned(const LatitudeSinCos& lat, double h_m, const Eigen::Vector3d& v,
                                   const Radii& r) {
  const double rn = r.prime_vertical_m + h_m;
  return {v.y() / rn, -v.x() / (r.meridian_m + h_m), -v.y() * lat.sin_lat / (lat.cos_lat * rn)};
}

Eigen::Vector3d coriolis_ned(double lat_rad, double h_m, const Eigen::Vector3d& v) {
  return (2.0 * earth_rate_ned(lat_rad) + transport_rate_ned(lat_rad, h_m, v)).cross(v);
}

Eigen::Vector3d normal_gravity_ned(double lat_rad, double h_m) {
  static const GeographicLib::NormalGravity& grav = GeographicLib::NormalGravity::WGS84();
  double gamma_north = 0.0;
  double gamma_up = 0.0;
  grav.Gravity(lat_rad * (180.0 / M_PI), h_m, gamma_north, gamma_up);
  return {gamma_north, 0.0, -gamma_up};
}

Eigen::Vector3d geodetic_to_ecef(double lat_rad, double lon_rad, double h_m) {
  const Radii r = radii(lat_rad);
  const double cl = std::cos(lat_rad);
  return {(r.prime_vertical_m + h_m) * cl * std::cos(lon_rad),
          (r.prime_vertical_m + h_m) * cl * std::sin(lon_rad),
          (r.prime_vertical_m * (1.0 - kE2) + h_m) * std::sin(lat_rad)};
}

Geodetic ecef_to_geodetic(const Eigen::Vector3d& r) {
  static const GeographicLib::Geocentric& geo = GeographicLib::Geocentric::WGS84();
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double h = 0.0;
  geo.Reverse(r.x(), r.y(), r.z(), lat_deg, lon_deg, h);
  return {lat_deg * (M_PI / 180.0), lon_deg * (M_PI / 180.0), h};
}

Eigen::Matrix3d ecef_to_ned(double lat_rad, double lon_rad) {
  const double sl = std::sin(lat_rad);
  const double cl = std::cos(lat_rad);
  const double so = std::sin(lon_rad);
  const double co = std::cos(lon_rad);
  Eigen::Matrix3d c;
  c << -sl * co, -sl * so, cl, -so, co, 0.0, -cl * co, -cl * so, -sl;
  return c;
}

Eigen::Vector3d ned_offset(const Geodetic& a, const Geodetic& b) {
  const Eigen::Vector3d d = geodetic_to_ecef(b.lat_rad, b.lon_rad, b.h_m) -
                            geodetic_to_ecef(a.lat_rad, a.lon_rad, a.h_m);
  return ecef_to_ned(a.lat_rad, a.lon_rad) * d;
}

Geodetic offset_by_ned(const Geodetic& a, const Eigen::Vector3d& d_ned_m) {
  const Eigen::Vector3d r = geodetic_to_ecef(a.lat_rad, a.lon_rad, a.h_m) +
                            ecef_to_ned(a.lat_rad, a.lon_rad).transpose() * d_ned_m;
  return ecef_to_geodetic(r);
}

Eigen::Quaterniond rotation_vector_to_quaternion(const Eigen::Vector3d& phi) {
  const double a2 = phi.squaredNorm();
  double c = 0.0;
  double s = 0.0;  // sin(|φ|/2)/|φ|
  if (a2 < 1e-8) {
    // Taylor series, exact to double precision for |φ| < 1e-4.
    c = 1.0 - a2 / 8.0 + a2 * a2 / 384.0;
    s = 0.5 - a2 / 48.0 + a2 * a2 / 3840.0;
  } else {
    const double a = std::sqrt(a2);
    c = std::cos(0.5 * a);
    s = std::sin(0.5 * a) / a;
  }
  return {c, s * phi.x(), s * phi.y(), s * phi.z()};
}

Eigen::Vector3d quaternion_to_rotation_vector(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in;
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v;
  const double angle = 2.0 * std::atan2(s, q.w());
  return v * (angle / s);
}

Eigen::Quaterniond euler_to_quaternion(double roll, double pitch, double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

Eigen::Vector3d quaternion_to_euler(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d c = q.toRotationMatrix();  // C_b^n
  const double roll = std::atan2(c(2, 1), c(2, 2));
  const double pitch = std::asin(std::clamp(-c(2, 0), -1.0, 1.0));
  const double yaw = std::atan2(c(1, 0), c(0, 0));
  return {roll, pitch, yaw};
}

}  // namespace strapgrav::earth
