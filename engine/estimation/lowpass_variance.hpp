/**
 * @file lowpass_variance.hpp
 * @brief The 1-σ of the low-passed gravity product from the smoother's full
 *        error covariance, including the correlation of the smoothed errors
 *        between epochs.
 *
 * The product at an output time t_o is the normalised Gaussian-weighted mean
 * of the smoothed epochs (lowpass.hpp, gaussian_lowpass_times):
 * ĝ_o = Σ_j w_j h_jᵀx_j / Σ_j w_j, with h_j the functional of the error
 * state that the product reports (δg N, E, D; for the held vertical product,
 * gravity_product.hpp hold_vertical_bias, δg_D − (C_b^n b_a)_D). Its error
 * variance is
 *
 *   Var_o = Σ_i w_i² h_iᵀP^s_i h_i + 2 Σ_i w_i h_iᵀ Σ_{j>i} w_j P^s_{i,j} h_j,
 *
 * and the RTS smoother gives the cross-covariances of the smoothed errors
 * recursively, P^s_{i,j} = A_i P^s_{i+1,j} (A_i the smoother gain; Rauch,
 * Tung & Striebel 1965; Shumway & Stoffer 1982 for the lag-one form). So for
 * each output a 24×3 accumulator U_i = Σ_{j>i} w_j P^s_{i,j} h_j obeys
 * U_i = A_i (w_{i+1} P^s_{i+1} h_{i+1} + U_{i+1}), evaluated in the
 * smoother's own backward pass: exact, no assumption on the correlation
 * (the conservative alternative, a low-pass of σ, assumes full correlation
 * within the kernel and overstates the product's σ about twofold for a
 * navigation-grade IMU).
 *
 * Cost: one 24×24 by 24×3 product per epoch and active output. The σ is
 * evaluated at anchor times every `anchor_interval_s` (it varies on the
 * scale of the filter length) and interpolated linearly between them.
 */
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "engine/core/time_interval.hpp"
#include "engine/nav/error_state.hpp"

namespace strapgrav {

/// σ of the low-passed product at one anchor time.
struct LowpassSigmaSample {
  double time_s = 0.0;                                 ///< GPS s
  Eigen::Vector3d sigma_mps2 = Eigen::Vector3d::Zero();///< 1-σ of δg N, E, D (NaN: no product here)
};

/**
 * @brief Accumulates Var_o over the smoother's backward pass.
 */
class LowpassVariance {
 public:
  /**
   * @param t_first_s, t_last_s  span of the smoothed epochs, s
   * @param length_s             product filter length L (lowpass.hpp)
   * @param anchor_interval_s    spacing of the σ anchors, s (> 0)
   * @param excluded             intervals whose epochs carry no weight (the
   *                             parked periods the product cuts out)
   * @param hold_vertical_bias   the vertical functional is δg_D − (C_b^n b_a)_D
   * @throws std::invalid_argument on a non-positive length or interval
   */
  LowpassVariance(double t_first_s, double t_last_s, double length_s, double anchor_interval_s,
                  std::vector<TimeInterval> excluded, bool hold_vertical_bias);

  /**
   * @brief One smoothed epoch, in the backward order of the smoother (time
   *        decreasing, every stored epoch).
   * @param time_s     epoch time
   * @param q_nb       body-to-NED attitude at the epoch
   * @param gain       smoother gain A_i linking it to the next (later) epoch
   *                   (zero at the last epoch)
   * @param p_smoothed P^s_i
   */
  void add_backward(double time_s, const Eigen::Quaterniond& q_nb, const ErrorMatrix& gain,
                    const ErrorMatrix& p_smoothed);

  /// σ at every anchor (time ascending).
  [[nodiscard]] std::vector<LowpassSigmaSample> result() const;

 private:
  struct Anchor {
    double time_s = 0.0;
    bool started = false;
    Eigen::Matrix<double, kNumErrorStates, 3> v = Eigen::Matrix<double, kNumErrorStates, 3>::Zero();
    Eigen::Vector3d var = Eigen::Vector3d::Zero();
    double weight_sum = 0.0;
    double nearest_s = 0.0;
  };
  [[nodiscard]] bool excluded(double t) const;

  double sigma_t_s_;
  double reach_s_;
  std::vector<TimeInterval> excluded_;
  bool hold_;
  std::vector<Anchor> anchors_;
  std::size_t hi_;           ///< one past the last anchor that may still be active
  double last_time_s_;
};

/// Linear interpolation of the anchors at t (NaN outside or next to a NaN anchor).
[[nodiscard]] Eigen::Vector3d interpolate_sigma(const std::vector<LowpassSigmaSample>& anchors, double t);

}  // namespace strapgrav
