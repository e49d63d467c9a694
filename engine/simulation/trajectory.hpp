/**
 * @file trajectory.hpp
 * @brief The simulator's truth: a C⁴ spline trajectory (position and
 *        attitude) with its exact velocity, acceleration, specific force and
 *        angular rate, and the exact IMU increments over any interval.
 *
 * Kinematics (Groves 2013, eq. 2.111, 5.54; Titterton & Weston 2004, ch. 3):
 *  - v_N = (M+h)·φ̇,  v_E = (N+h)·cos φ·λ̇,  v_D = −ḣ, differentiated once more
 *    with dM/dφ and dN/dφ for the NED acceleration v̇;
 *  - f^n = v̇ + (2ω_ie + ω_en) × v − g^n (gravity = normal + disturbance);
 *  - ω_nb^b from the Z-Y-X Euler rates, ω_ib^b = ω_nb^b + C_n^b (ω_ie + ω_en);
 *  - Δv = ∫ C_n^b f^n dt and Δθ = ∫ ω_ib^b dt by 4-point Gauss–Legendre
 *    quadrature per interval (error ~ Δt⁸·f⁽⁸⁾: far below double precision
 *    at IMU rates).
 * The disturbance seen by the specific force is sampled along the path at
 * 5 Hz and interpolated by a cubic Hermite (Catmull–Rom) curve in time; the
 * difference from the field at the point is < 1e-5 mGal for the smallest
 * wavelengths of the synthetic fields.
 */
#pragma once

#include <vector>

#include "engine/math/bspline.hpp"
#include "engine/simulation/flight_path.hpp"
#include "engine/earth/gravity_model.hpp"
#include "engine/core/types.hpp"

namespace strapgrav {

/// Everything the truth knows at one instant.
struct TruthPoint {
  NavState nav;                        ///< position, velocity, attitude
  Eigen::Vector3d accel_ned_mps2;      ///< v̇ (time derivative of the NED components)
  Eigen::Vector3d omega_nb_b_radps;    ///< body rate relative to NED, body frame
  Eigen::Vector3d omega_ib_b_radps;    ///< inertial body rate (gyro truth)
  Eigen::Vector3d f_b_mps2;            ///< specific force (accelerometer truth)
  Eigen::Vector3d dg_ned_mps2;         ///< gravity disturbance used by f_b
  Eigen::Vector3d euler_rad;           ///< roll, pitch, yaw (yaw unwrapped)
};

/**
 * @brief The truth trajectory of one simulated flight.
 */
class Trajectory {
 public:
  /**
   * @param path      sampled flight (control points)
   * @param start_gps_s GPS time of relative time 0
   * @param field     gravity disturbance (nullptr = none); must outlive this
   */
  Trajectory(const FlightPath& path, double start_gps_s, const DisturbanceField* field);

  /**
   * @brief Truth at time t_rel after the start. All computation is in
   *        relative time: absolute GPS seconds (~1e9) carry only ~1e-7 s of
   *        resolution, which would misplace quadrature nodes.
   */
  [[nodiscard]] TruthPoint at_rel(double t_rel_s) const;

  /// Truth at GPS time t (convenience; resolution of t limits it to ~1e-7 s).
  [[nodiscard]] TruthPoint at(double t_gps_s) const { return at_rel(t_gps_s - start_); }

  /// Exact IMU increments over (t0_rel, t1_rel]; time_s = start + t1_rel.
  [[nodiscard]] ImuSample increments_rel(double t0_rel_s, double t1_rel_s) const;

  /// GPS time of the first sample.
  [[nodiscard]] double start_s() const { return start_; }
  /// GPS time of the last sample.
  [[nodiscard]] double end_s() const { return start_ + duration_; }
  /// The flight path the spline was built from.
  [[nodiscard]] const FlightPath& path() const { return path_; }

 private:
  const FlightPath& path_;
  double start_;
  double duration_;
  QuinticBSpline lat_, lon_, h_, roll_, pitch_, yaw_;
  double dg_dt_ = 0.2;
  std::vector<Eigen::Vector3d> dg_;  // disturbance samples at dg_dt_
  [[nodiscard]] Eigen::Vector3d disturbance(double t_rel) const;
};

}  // namespace strapgrav
