/**
 * @file gravity_process.hpp
 * @brief The stochastic model of the gravity disturbance in the error state:
 *        a random constant or the third-order Gauss–Markov process, in time
 *        or along the distance flown.
 *
 * Gravity disturbance per axis: the third-order Gauss–Markov process of
 * Jekeli (2001, §6.4 / Kwon & Jekeli 2001), transfer function 1/(s+β)³,
 * autocovariance C(τ) = σ²(1 + β|τ| + β²τ²/3) e^{−β|τ|} (falls to one half at
 * β|τ| ≈ 2.33). The realisation uses scaled derivatives so that every state
 * is in m/s²: with λ = 1/β,
 * ```
 * d/dξ [x1 x2 x3]ᵀ = (1/λ) [[0,1,0],[0,0,1],[−1,−3,−3]] [x1 x2 x3]ᵀ + [0 0 w]ᵀ,  q_ξ = 16σ²/(3λ)
 * ```
 * whose stationary covariance is σ²·[[1,0,−1/3],[0,1/3,0],[−1/3,0,1]].
 * The independent variable ξ is either time (λ a correlation time) or the
 * horizontal distance flown (λ a correlation distance; then F = (v_h/λ)·M and
 * q_t = v_h·q_ξ, so the process stands still when the aircraft does — the
 * right model for the static closure periods).
 */
#pragma once

#include <Eigen/Core>
#include <limits>

namespace strapgrav {

/// How the gravity disturbance is modelled.
enum class GravityProcessKind {
  kRandomConstant,  ///< δg constant, derivative states inactive (the system analysis)
  kGaussMarkov3,    ///< third-order Gauss–Markov process (the filter)
};

/// The independent variable of the gravity process.
enum class CorrelationDomain {
  kDistance,  ///< horizontal distance flown; λ is a correlation distance (m)
  kTime,      ///< time; λ is a correlation time (s)
};

/// Cross-covariance of x1 and x3 of the scaled GM3 process in units of σ².
inline constexpr double kGm3CovX1X3 = -1.0 / 3.0;
/// Variance of x2 of the scaled GM3 process in units of σ².
inline constexpr double kGm3VarX2 = 1.0 / 3.0;
/// Driving-noise density of the scaled GM3 process in units of σ²/λ.
inline constexpr double kGm3NoiseFactor = 16.0 / 3.0;

/**
 * @brief The gravity-disturbance process model, per NED axis.
 */
struct GravityProcessModel {
  /// Process kind.
  GravityProcessKind kind = GravityProcessKind::kGaussMarkov3;
  /// Independent variable.
  CorrelationDomain domain = CorrelationDomain::kDistance;
  /// 1-σ of δg N, E, D, m/s² (defaults 10, 10, 20 mGal).
  Eigen::Vector3d sigma_mps2{10e-5, 10e-5, 20e-5};
  /// λ = 1/β per axis in the distance domain, m.
  Eigen::Vector3d correlation_distance_m{5000.0, 5000.0, 5000.0};
  /// λ = 1/β per axis in the time domain, s.
  Eigen::Vector3d correlation_time_s{60.0, 60.0, 60.0};
  /// Near-ground process (distance domain): below `ground_h_m` +
  /// `near_ground_band_m` the field is far rougher than at survey altitude
  /// (the sources are close: a disturbance changes by tens of mGal between
  /// the parking position and a few hundred metres up), so there the
  /// correlation distance is `near_ground_correlation_m` and the distance
  /// runs along the 3-D path (climbs and descents cross the field
  /// vertically). Without it a take-off through such a field is misfitted
  /// and the misfit is pushed into the accelerometer biases and the tilt,
  /// which carry it into every line. NaN `ground_h_m` disables it.
  double ground_h_m = std::numeric_limits<double>::quiet_NaN();
  /// Height band above the ground of the near-ground process, m.
  double near_ground_band_m = 1000.0;
  /// Correlation distance of the near-ground process, m.
  double near_ground_correlation_m = 1000.0;
};

}  // namespace strapgrav
