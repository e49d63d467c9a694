/**
 * @file types.hpp
 * @brief Value types shared by every layer: IMU samples, GNSS fixes and the
 *        navigation state.
 *
 * Conventions (DESIGN.md): SI units, body frame FRD, navigation frame NED on
 * the WGS84 ellipsoid, attitude as the unit quaternion body->NED, time in GPS
 * seconds (continuous).
 */
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>

namespace strapgrav {

/// A quiet NaN, the marker of a missing optional value.
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/**
 * @brief One IMU record: velocity and angle increments over the interval
 *        that ends at time_s, in the body frame (FRD).
 */
struct ImuSample {
  double time_s = 0.0;                           ///< end of the interval, GPS s
  Eigen::Vector3d dv_mps = Eigen::Vector3d::Zero();    ///< ∫ f_b dt, m/s
  Eigen::Vector3d dtheta_rad = Eigen::Vector3d::Zero();///< ∫ ω_ib^b dt, rad
  double temp_c = kNaN;                          ///< sensor temperature, °C (optional)
};

/**
 * @brief One GNSS solution: antenna position and velocity with optional 1-σ.
 */
struct GnssFix {
  double time_s = 0.0;   ///< GPS s
  double lat_rad = 0.0;  ///< geodetic latitude, WGS84
  double lon_rad = 0.0;  ///< longitude
  double h_m = 0.0;      ///< ellipsoidal height
  Eigen::Vector3d vel_ned_mps = Eigen::Vector3d::Constant(kNaN);  ///< NaN if absent
  Eigen::Vector3d sigma_pos_ned_m = Eigen::Vector3d::Constant(kNaN);   ///< NaN if absent
  Eigen::Vector3d sigma_vel_ned_mps = Eigen::Vector3d::Constant(kNaN); ///< NaN if absent

  /// True when all three velocity components are present.
  [[nodiscard]] bool has_velocity() const { return vel_ned_mps.allFinite(); }
};

/**
 * @brief Navigation state of the IMU reference point.
 */
struct NavState {
  double time_s = 0.0;   ///< GPS s
  double lat_rad = 0.0;  ///< geodetic latitude
  double lon_rad = 0.0;  ///< longitude
  double h_m = 0.0;      ///< ellipsoidal height
  Eigen::Vector3d vel_ned_mps = Eigen::Vector3d::Zero();  ///< velocity in NED
  Eigen::Quaterniond q_nb = Eigen::Quaterniond::Identity();  ///< body -> NED
};

}  // namespace strapgrav
