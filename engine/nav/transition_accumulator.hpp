/**
 * @file transition_accumulator.hpp
 * @brief The transition matrix and discrete process noise of one covariance
 *        interval, accumulated over the mechanization steps it spans.
 */
#pragma once

#include <Eigen/Core>

#include "engine/core/types.hpp"
#include "engine/nav/error_model_config.hpp"
#include "engine/nav/error_state.hpp"
#include "engine/nav/error_state_model.hpp"

namespace strapgrav {

/**
 * @brief How an accumulated transition over several IMU epochs is formed.
 */
enum class TransitionMode {
  /// Φ = I + A + A²/2 + A³/6 with A = F̄Δt, F̄ from the interval means of
  /// f^n, C_b^n and the nominal state (A = ∫F dt exactly, because F is
  /// linear in f^n and C_b^n): the product of the per-epoch transitions up to
  /// commutator terms, and to third order so that the δr ← b_ω chain
  /// (f Δt³/6) is kept. Fast: three 24×24 products per covariance epoch.
  kSecondOrderMean,
  /// Φ = Π_k exp(F_k dt_k) over the IMU epochs, each factor to second order
  /// (I + F_k dt_k + ½(F_k dt_k)²), F_k at the step midpoint (dense; for
  /// validation and studies).
  kProduct,
};

/**
 * @brief Accumulates the mechanization steps of one covariance interval and
 *        forms its transition matrix and discrete process noise.
 *
 * Feed it every mechanization step; costs O(1) per IMU epoch in
 * kSecondOrderMean mode (no allocation).
 */
class TransitionAccumulator {
 public:
  /// @param mode how Φ is formed
  explicit TransitionAccumulator(TransitionMode mode = TransitionMode::kSecondOrderMean)
      : mode_(mode) {}

  /// Start a new interval (empty: Φ = I, Q_d = 0).
  void reset();

  /**
   * @brief Add one mechanization step.
   * @param before   nominal state at the start of the step
   * @param after    nominal state at its end
   * @param dv_b_mps the bias-corrected velocity increment of the step, body
   * @param config   error model (used in kProduct mode at every step)
   */
  void add(const NavState& before, const NavState& after, const Eigen::Vector3d& dv_b_mps,
           const ErrorModelConfig& config);

  /// Duration of the interval so far, s.
  [[nodiscard]] double duration_s() const { return dt_; }
  /// Number of steps in the interval.
  [[nodiscard]] int steps() const { return steps_; }
  /// Interval-mean linearization point (requires at least one step).
  [[nodiscard]] LinearizationPoint mean_point() const;
  /// Transition matrix of the interval.
  [[nodiscard]] ErrorMatrix transition(const ErrorModelConfig& config) const;
  /// Discrete process noise of the interval for a transition matrix phi.
  [[nodiscard]] ErrorMatrix process_noise(const ErrorMatrix& phi,
                                          const ErrorModelConfig& config) const;

 private:
  TransitionMode mode_;
  int steps_ = 0;
  double dt_ = 0.0;
  double lat_dt_ = 0.0;
  double h_dt_ = 0.0;
  double speed_dt_ = 0.0;
  Eigen::Vector3d v_dt_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_dt_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d c_dt_ = Eigen::Matrix3d::Zero();
  ErrorMatrix product_ = ErrorMatrix::Identity();
};

}  // namespace strapgrav
