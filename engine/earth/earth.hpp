/**
 * @file earth.hpp
 * @brief WGS84 earth model: radii of curvature, earth and transport rates,
 *        normal gravity (GeographicLib::NormalGravity), frame conversions.
 *
 * Formulas follow Groves, "Principles of GNSS, Inertial, and Multisensor
 * Integrated Navigation Systems", 2nd ed. (2013), ch. 2 and 5, and
 * Jekeli, "Inertial Navigation Systems with Geodetic Applications" (2001).
 */
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/core/units.hpp"

namespace strapgrav::earth {

/// WGS84 semi-major axis a, m.
inline constexpr double kA_m = 6378137.0;
/// WGS84 flattening f.
inline constexpr double kF = 1.0 / 298.257223563;
/// WGS84 first eccentricity squared e² = f(2 − f).
inline constexpr double kE2 = kF * (2.0 - kF);
/// WGS84 earth rotation rate ω_ie, rad/s.
inline constexpr double kOmegaIe_radps = 7.292115e-5;
/// WGS84 geocentric gravitational constant GM, m³/s².
inline constexpr double kGM_m3ps2 = 3.986004418e14;

/// Meridian (M) and prime-vertical (N) radii of curvature, m.
struct Radii {
  double meridian_m;      ///< M(φ) = a(1−e²)/(1−e² sin²φ)^{3/2}
  double prime_vertical_m;///< N(φ) = a/(1−e² sin²φ)^{1/2}
};

/**
 * @brief sin φ and cos φ of a geodetic latitude, evaluated once by callers
 *        that need the radii and the rates at one point (the mechanization's
 *        cache, the error model's system matrix).
 */
struct LatitudeSinCos {
  double sin_lat;  ///< sin φ
  double cos_lat;  ///< cos φ
  /// Of the latitude lat_rad.
  explicit LatitudeSinCos(double lat_rad) : sin_lat(std::sin(lat_rad)), cos_lat(std::cos(lat_rad)) {}
};

/// Radii of curvature at geodetic latitude lat_rad (Groves eq. 2.105–2.106).
[[nodiscard]] Radii radii(double lat_rad);

/// Same, from sin φ and cos φ.
[[nodiscard]] Radii radii(const LatitudeSinCos& lat);

/// Earth rotation rate ω_ie resolved in NED, from sin φ and cos φ.
[[nodiscard]] inline Eigen::Vector3d earth_rate_ned(const LatitudeSinCos& lat) {
  return {kOmegaIe_radps * lat.cos_lat, 0.0, -kOmegaIe_radps * lat.sin_lat};
}

/// Earth rotation rate ω_ie resolved in NED at latitude lat_rad.
[[nodiscard]] inline Eigen::Vector3d earth_rate_ned(double lat_rad) {
  return earth_rate_ned(LatitudeSinCos(lat_rad));
}

/**
 * @brief Transport rate ω_en^n of the NED frame over the ellipsoid
 *        (Groves eq. 5.44), with tan φ given:
 *        (v_E/(N+h), −v_N/(M+h), −v_E tanφ/(N+h)).
 *
 * The products are bit-for-bit sensitive to how −v_E tanφ/(N+h) is rounded,
 * and three roundings are in use: tan φ from std::tan (the overload below:
 * the simulator, the alignment), tan φ = sin φ/cos φ (the error model's
 * system matrix, which needs that tan φ for its other terms) and the
 * division by cos φ·(N+h) (the sin/cos overload: the mechanization).
 * Making them one is a change of the products, not a refactoring.
 */
[[nodiscard]] Eigen::Vector3d transport_rate_ned_tan(double tan_lat, double h_m,
                                                     const Eigen::Vector3d& vel_ned_mps,
                                                     const Radii& r);

/// Transport rate at latitude lat_rad (tan φ from std::tan; see transport_rate_ned_tan).
[[nodiscard]] Eigen::Vector3d transport_rate_ned(double lat_rad, double h_m,
                                                 const Eigen::Vector3d& vel_ned_mps,
                                                 const Radii& r);

/// Transport rate from sin φ and cos φ: −v_E sinφ/(cosφ (N+h)) last (see
/// transport_rate_ned_tan).
[[nodiscard]] Eigen::Vector3d transport_rate_ned(const LatitudeSinCos& lat, double h_m,
                                                 const Eigen::Vector3d& vel_ned_mps,
                                                 const Radii& r);

/// Same, computing the radii.
[[nodiscard]] inline Eigen::Vector3d transport_rate_ned(double lat_rad, double h_m,
                                                        const Eigen::Vector3d& vel_ned_mps) {
  return transport_rate_ned(lat_rad, h_m, vel_ned_mps, radii(lat_rad));
}

/**
 * @brief Coriolis and transport term (2ω_ie + ω_en) × v in NED, m/s²,
 *        subtracted in the NED velocity equation (Groves eq. 5.54).
 */
[[nodiscard]] Eigen::Vector3d coriolis_ned(double lat_rad, double h_m,
                                           const Eigen::Vector3d& vel_ned_mps);

/**
 * @brief WGS84 normal gravity vector (gravitation plus centrifugal) in NED at
 *        the point, m/s², from GeographicLib::NormalGravity::WGS84() — exact
 *        closed form at any height, including its small north component.
 */
[[nodiscard]] Eigen::Vector3d normal_gravity_ned(double lat_rad, double h_m);

/// The name of the normal-gravity model of normal_gravity_ned, as products
/// record it (product.json, the XYZ header): the model itself, not a formula
/// that approximates it (DESIGN.md "Conventions").
inline constexpr const char* kNormalGravityModelName =
    "WGS84 normal gravity, closed form at the point's latitude and ellipsoidal height "
    "(GeographicLib::NormalGravity::WGS84, gravitation plus centrifugal)";

/// Geodetic (lat, lon, h) -> ECEF, m.
[[nodiscard]] Eigen::Vector3d geodetic_to_ecef(double lat_rad, double lon_rad, double h_m);

/// Geodetic coordinates.
struct Geodetic {
  double lat_rad;  ///< geodetic latitude
  double lon_rad;  ///< longitude
  double h_m;      ///< ellipsoidal height
};

/// ECEF -> geodetic (GeographicLib::Geocentric, exact to round-off).
[[nodiscard]] Geodetic ecef_to_geodetic(const Eigen::Vector3d& r_ecef_m);

/// Rotation matrix C_e^n (ECEF -> NED) at (lat, lon) (Groves eq. 2.150).
[[nodiscard]] Eigen::Matrix3d ecef_to_ned(double lat_rad, double lon_rad);

/**
 * @brief Offset of a point b from a point a, resolved in NED at a, m
 *        (exact, through ECEF).
 */
[[nodiscard]] Eigen::Vector3d ned_offset(const Geodetic& a, const Geodetic& b);

/**
 * @brief The point at NED offset d_ned_m from a (exact, through ECEF).
 */
[[nodiscard]] Geodetic offset_by_ned(const Geodetic& a, const Eigen::Vector3d& d_ned_m);

/// Skew-symmetric matrix [v×], so that [v×] w = v × w.
[[nodiscard]] inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

/// Quaternion of the rotation vector phi (exact, with a series near zero).
[[nodiscard]] Eigen::Quaterniond rotation_vector_to_quaternion(const Eigen::Vector3d& phi_rad);

/// Rotation vector of a quaternion (inverse of rotation_vector_to_quaternion).
[[nodiscard]] Eigen::Vector3d quaternion_to_rotation_vector(const Eigen::Quaterniond& q);

/// Roll, pitch, yaw (Z-Y-X) in radians -> quaternion body->NED.
[[nodiscard]] Eigen::Quaterniond euler_to_quaternion(double roll_rad, double pitch_rad,
                                                     double yaw_rad);

/// Quaternion body->NED -> (roll, pitch, yaw), Z-Y-X, radians, yaw in (−π, π].
[[nodiscard]] Eigen::Vector3d quaternion_to_euler(const Eigen::Quaterniond& q_nb);

}  // namespace strapgrav::earth
