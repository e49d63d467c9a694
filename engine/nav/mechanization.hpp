/**
 * @file mechanization.hpp
 * @brief Strapdown mechanization in the local-level NED frame from IMU
 *        increments.
 *
 * The algorithm is the classic two-sample one of Savage ("Strapdown Inertial
 * Navigation Integration Algorithm Design", JGCD 21(1–2), 1998) in the form of
 * Shin (2005) and KF-GINS:
 *  - attitude: body rotation vector with two-sample coning correction
 *    φ = Δθ_k + (1/12) Δθ_{k−1} × Δθ_k, navigation-frame rotation
 *    ζ = (ω_ie + ω_en)·Δt at the interval's midpoint;
 *  - velocity: specific-force increment with rotation and two-sample sculling
 *    correction Δv_f = Δv_k + ½Δθ_k×Δv_k + (1/12)(Δθ_{k−1}×Δv_k + Δv_{k−1}×Δθ_k),
 *    resolved with (I − ½[ζ×]) C_b^n(k−1); gravity and Coriolis at the
 *    extrapolated midpoint;
 *  - position: trapezoidal in (h, φ, λ) with radii at the midpoint.
 * Works at any IMU rate (50–1000 Hz); the increments of sample k cover
 * (t_{k−1}, t_k].
 */
#pragma once

#include "engine/earth/gravity_model.hpp"
#include "engine/core/types.hpp"

namespace strapgrav {

/**
 * @brief Earth rate, transport rate and gravity at the last interval's
 *        midpoint, kept between steps to extrapolate the next midpoint.
 */
struct MechanizationCache {
  bool valid = false;                 ///< false: evaluate at the state first
  earth::Radii radii{0.0, 0.0};       ///< M, N at the midpoint
  double cos_lat = 1.0;               ///< cos φ at the midpoint
  Eigen::Vector3d w_ie = Eigen::Vector3d::Zero();  ///< ω_ie^n
  Eigen::Vector3d w_en = Eigen::Vector3d::Zero();  ///< ω_en^n
  Eigen::Vector3d g = Eigen::Vector3d::Zero();     ///< gravity g^n

  /// Evaluates everything at the point with velocity v.
  void evaluate(double lat_rad, double lon_rad, double h_m, const Eigen::Vector3d& v,
                const GravityModel& gravity);
};

/**
 * @brief One mechanization step with a cache of the previous midpoint
 *        (what Strapdown uses; the cache is updated).
 */
[[nodiscard]] NavState mechanize(const NavState& prev, const ImuSample& prev_imu,
                                 const ImuSample& cur, const GravityModel& gravity,
                                 MechanizationCache& cache);

/**
 * @brief One mechanization step: the state at the end of `cur`'s interval
 *        from the state at its start.
 * @param prev      navigation state at t_{k−1}
 * @param prev_imu  the previous sample (for coning/sculling); pass `cur`
 *                  itself at the first epoch
 * @param cur       the sample whose interval is (prev.time_s, cur.time_s]
 * @param gravity   gravity model
 * @return state at cur.time_s
 */
[[nodiscard]] NavState mechanize(const NavState& prev, const ImuSample& prev_imu,
                                 const ImuSample& cur, const GravityModel& gravity);

/**
 * @brief A running strapdown navigator: keeps the state and the previous
 *        sample between steps.
 */
class Strapdown {
 public:
  /// @param initial state at the start of the first sample's interval
  /// @param gravity gravity model, must outlive the navigator
  Strapdown(const NavState& initial, const GravityModel& gravity)
      : state_(initial), gravity_(gravity) {}

  /// Advance by one sample; returns the new state.
  const NavState& update(const ImuSample& s);

  /// Current state.
  [[nodiscard]] const NavState& state() const { return state_; }
  /// Replace the state (closed-loop error correction); keeps the sample history.
  void set_state(const NavState& s);

 private:
  NavState state_;
  const GravityModel& gravity_;
  ImuSample prev_{};
  bool have_prev_ = false;
  MechanizationCache cache_;
};

}  // namespace strapgrav
