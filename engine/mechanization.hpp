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

#include "engine/gravity_model.hpp"
#include "engine/types.hpp"

namespace strapgrav {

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
  void set_state(const NavState& s) { state_ = s; }

 private:
  NavState state_;
  const GravityModel& gravity_;
  ImuSample prev_{};
  bool have_prev_ = false;
};

}  // namespace strapgrav
