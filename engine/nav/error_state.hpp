/**
 * @file error_state.hpp
 * @brief The error state of the strapdown gravimetry filter: its 24 states
 *        and their blocks, the auxiliary (non-navigation) part of the total
 *        state, and the maps between the total state and its error (the
 *        closed-loop correction, its inverse, the navigation error).
 *
 * ## State vector (estimate − truth throughout)
 * | index | block | meaning | unit |
 * |---|---|---|---|
 * | 0–2   | δr   | position error N, E, D: δr_N = (M+h)δφ, δr_E = (N+h)cosφ δλ, δr_D = −δh | m |
 * | 3–5   | δv   | velocity error v̂ − v, NED | m/s |
 * | 6–8   | ψ    | attitude error, NED: Ĉ_b^n = (I + [ψ×]) C_b^n | rad |
 * | 9–11  | δb_a | accelerometer bias error b̂_a − b_a, body | m/s² |
 * | 12–14 | δb_ω | gyro bias error b̂_ω − b_ω, body | rad/s |
 * | 15–17 | δg   | gravity-disturbance error δĝ − δg, NED (x1 of the GM3 process) | m/s² |
 * | 18–20 | x2   | scaled first derivative λ·dδg/dξ, NED | m/s² |
 * | 21–23 | x3   | scaled second derivative λ²·d²δg/dξ², NED | m/s² |
 *
 * The attitude error is the ψ-angle of Groves (2013, §14.2.4, eq. 14.63 ff.):
 * a small rotation of the *true* navigation frame that takes the true
 * attitude to the computed one. The gravity block is ordered by derivative
 * (all x1, then all x2, then all x3) so that every 3×3 block of F is a
 * diagonal or full 3-vector coupling; the brief's per-axis (δg, δg', δg'')
 * triplets are the same process up to this permutation and the scaling of
 * gravity_process.hpp.
 */
#pragma once

#include <Eigen/Core>

#include "engine/core/types.hpp"

namespace strapgrav {

/// Number of error states.
inline constexpr int kNumErrorStates = 24;
/// Number of navigation error states (δr, δv, ψ).
inline constexpr int kNumNavStates = 9;
/// Number of auxiliary states (biases and the gravity process).
inline constexpr int kNumAuxStates = kNumErrorStates - kNumNavStates;

/// Error-state vector.
using ErrorVector = Eigen::Matrix<double, kNumErrorStates, 1>;
/// Error-state square matrix (F, Φ, P, Q).
using ErrorMatrix = Eigen::Matrix<double, kNumErrorStates, kNumErrorStates>;
/// A three-row observation matrix.
using ObservationMatrix3 = Eigen::Matrix<double, 3, kNumErrorStates>;
/// Auxiliary-state vector (b_a, b_ω, gravity process).
using AuxVector = Eigen::Matrix<double, kNumAuxStates, 1>;
/// Navigation error vector (δr, δv, ψ).
using NavErrorVector = Eigen::Matrix<double, kNumNavStates, 1>;

/// First indices of the 3-blocks of the error state.
namespace es {
inline constexpr int kPos = 0;    ///< δr N, E, D (m)
inline constexpr int kVel = 3;    ///< δv N, E, D (m/s)
inline constexpr int kAtt = 6;    ///< ψ N, E, D (rad)
inline constexpr int kBa = 9;     ///< δb_a x, y, z (m/s²)
inline constexpr int kBg = 12;    ///< δb_ω x, y, z (rad/s)
inline constexpr int kDg = 15;    ///< δg N, E, D, GM3 state x1 (m/s²)
inline constexpr int kDg1 = 18;   ///< GM3 state x2 = λ·dδg/dξ, N, E, D (m/s²)
inline constexpr int kDg2 = 21;   ///< GM3 state x3 = λ²·d²δg/dξ², N, E, D (m/s²)
}  // namespace es

/**
 * @brief The non-navigation part of the total state: the bias estimates and
 *        the gravity-process estimate that the mechanization uses.
 */
struct AuxiliaryState {
  Eigen::Vector3d accel_bias_mps2 = Eigen::Vector3d::Zero();  ///< b̂_a, body
  Eigen::Vector3d gyro_bias_radps = Eigen::Vector3d::Zero();  ///< b̂_ω, body
  /// GM3 states [x1 N,E,D; x2 N,E,D; x3 N,E,D], m/s²; x1 is δĝ.
  Eigen::Matrix<double, 9, 1> gravity = Eigen::Matrix<double, 9, 1>::Zero();

  /// δĝ N, E, D, m/s².
  [[nodiscard]] Eigen::Vector3d gravity_disturbance() const { return gravity.head<3>(); }
  /// As the 15-vector ordered like error states 9–23.
  [[nodiscard]] AuxVector to_vector() const;
  /// From the 15-vector ordered like error states 9–23.
  [[nodiscard]] static AuxiliaryState from_vector(const AuxVector& v);
};

/**
 * @brief Closed-loop correction: remove the estimated error δx from the
 *        total state (truth = estimate − error):
 *        φ −= δr_N/(M+h), λ −= δr_E/((N+h)cosφ), h += δr_D, v −= δv,
 *        C_b^n ← exp(−[ψ×]) Ĉ_b^n, b̂ −= δb, δĝ-process −= δx_g.
 */
void apply_correction(const ErrorVector& dx, NavState& nav, AuxiliaryState& aux);

/**
 * @brief The inverse of apply_correction: the estimate that has error dx
 *        about a true state (for simulations and tests).
 */
void add_error(const ErrorVector& dx, NavState& nav, AuxiliaryState& aux);

/**
 * @brief Navigation error (δr, δv, ψ) of an estimate with respect to a truth,
 *        in the definitions above (δr from the curvilinear differences at the
 *        truth, ψ the rotation vector of Ĉ Cᵀ).
 */
[[nodiscard]] NavErrorVector navigation_error(const NavState& estimate, const NavState& truth);

}  // namespace strapgrav
