/**
 * @file error_state_model.hpp
 * @brief The 24-state error model of the strapdown gravimetry filter: the one
 *        implementation of F, Φ and Q that the EKF, the observability
 *        analysis and the error-propagation study share.
 *
 * The state and its correction are in error_state.hpp, the active states in
 * error_state_layout.hpp, the model's configuration in error_model_config.hpp
 * (sensor_noise.hpp, gravity_process.hpp), H in gnss_observation.hpp, the
 * a-priori covariance in initial_uncertainty.hpp and the transition of a
 * covariance interval in transition_accumulator.hpp.
 *
 * ## Measurement model of the sensors (what the signs follow from)
 * f̃_b = f_b + b_a + w_a, ω̃_ib = ω_ib + b_ω + w_ω; the mechanization uses
 * f̂_b = f̃_b − b̂_a and ω̂_ib = ω̃_ib − b̂_ω, so δf_b = −δb_a + w_a and
 * δω_ib = −δb_ω + w_ω. The mechanization's gravity is γ(φ̂, ĥ) + δĝ (the
 * gravity estimate is fed back like everything else), the truth's is
 * γ(φ, h) + δg.
 *
 * ## Error dynamics (derived for these definitions; Groves 2013 eq. 14.64–14.71,
 * Jekeli 2001 §7.2, Shin 2005 §2.5 with ψ = −φ)
 * ```
 * δṙ = F_rr δr + δv
 * δv̇ = F_vr δr + F_vv δv − [f^n×] ψ − C_b^n δb_a + δg
 * ψ̇  = F_ψr δr + F_ψv δv − [ω_in^n×] ψ − C_b^n δb_ω
 * ```
 * with (R_M = M+h, R_N = N+h, Ω = ω_ie, ω_in = ω_ie + ω_en)
 * - F_rr = [[−v_D/R_M, 0, v_N/R_M], [v_E tanφ/R_M, −v_D/R_N − v_N tanφ/R_M, v_E/R_N], 0]
 *   (time derivative of the curvilinear-to-metric factors);
 * - F_vr = [v×](2 ∂ω_ie/∂δr + ∂ω_en/∂δr) + Γ, F_vv = −[(2ω_ie + ω_en)×] + [v×] ∂ω_en/∂δv
 *   (Coriolis and transport-rate errors), Γ = ∂γ^n/∂δr the normal-gravity
 *   gradient (radial free-air term and latitude terms, from GeographicLib by
 *   central differences);
 * - F_ψr = −(∂ω_ie/∂δr + ∂ω_en/∂δr), F_ψv = −∂ω_en/∂δv;
 * - ∂ω_ie/∂δr: column N = (−Ω sinφ, 0, −Ω cosφ)/R_M;
 *   ∂ω_en/∂δr: column N = (0, 0, −v_E/(cos²φ R_M R_N)), column D =
 *   (v_E/R_N², −v_N/R_M², −v_E tanφ/R_N²); ∂ω_en/∂δv = [[0, 1/R_N, 0], [−1/R_M, 0, 0], [0, −tanφ/R_N, 0]].
 *
 * This gives METHODS.md's F23 = −[C_b^n f_b ×] and F33 = −Ω_in. The
 * *simplified* model (ErrorModelKind::kSimplified) keeps exactly F_rv = I,
 * F_vψ, F_v,ba, F_vg, F_ψ,bω and the bias/gravity processes; it drops F_rr,
 * F_vr (including Γ), F_vv, F_ψr, F_ψv and F_ψψ (Ω_in = 0).
 *
 * ## Sensor and gravity processes
 * The bias processes (sensor_noise.hpp) and the gravity process
 * (gravity_process.hpp) enter F through their decay rates and the GM3
 * dynamics, Q through their driving-noise densities.
 */
#pragma once

#include <Eigen/Core>

#include "engine/core/types.hpp"
#include "engine/nav/error_model_config.hpp"
#include "engine/nav/error_state.hpp"

namespace strapgrav {

/**
 * @brief The nominal quantities F depends on: at an instant, or the means
 *        over a propagation interval.
 */
struct LinearizationPoint {
  double lat_rad = 0.0;                                 ///< geodetic latitude
  double h_m = 0.0;                                     ///< ellipsoidal height
  Eigen::Vector3d vel_ned_mps = Eigen::Vector3d::Zero();///< velocity, NED
  Eigen::Vector3d f_ned_mps2 = Eigen::Vector3d::Zero(); ///< specific force C_b^n f_b
  Eigen::Matrix3d c_nb = Eigen::Matrix3d::Identity();   ///< C_b^n (or its interval mean)
  double horizontal_speed_mps = 0.0;                    ///< |v_h| (gravity process in distance)
};

/**
 * @brief Linearization point of a navigation state and the bias-corrected
 *        specific force f̂_b in the body frame.
 */
[[nodiscard]] LinearizationPoint linearization_point(const NavState& nav,
                                                     const Eigen::Vector3d& f_b_mps2);

/**
 * @brief Normal-gravity gradient Γ = ∂γ^n/∂δr (NED metres), 1/s², from
 *        GeographicLib normal gravity by central differences in latitude and
 *        height (the east column is zero: γ does not depend on longitude).
 *        The last value is reused (per thread) while the point stays within
 *        1e-5 rad and 50 m of where it was computed: Γ changes by < 3e-5 of
 *        itself there.
 */
[[nodiscard]] Eigen::Matrix3d normal_gravity_gradient(double lat_rad, double h_m);

/**
 * @brief Continuous-time system matrix F (dδx/dt = F δx + G w), rows and
 *        columns of inactive states zero.
 *
 * F does not depend on the angular rate ω_ib^b in the ψ-angle model, which
 * is why it takes none (the lever-arm observation H_velocity does).
 */
[[nodiscard]] ErrorMatrix system_matrix(const LinearizationPoint& point,
                                        const ErrorModelConfig& config);

/// F(state, f_b, config): system matrix at a navigation state (see above).
[[nodiscard]] ErrorMatrix system_matrix(const NavState& nav, const Eigen::Vector3d& f_b_mps2,
                                        const ErrorModelConfig& config);

/// First-order transition Φ = I + F·dt (METHODS.md, "The Kalman filter").
[[nodiscard]] ErrorMatrix transition_first_order(const ErrorMatrix& f, double dt_s);

/**
 * @brief Diagonal of the continuous process-noise density Q (E[w wᵀ] = Q δ(t−t')):
 *        VRW² on δv, ARW² on ψ, 2σ²/τ + q_rw on the biases, v_h·16σ²/(3λ)
 *        (distance) or 16σ²/(3λ) (time) on x3; zero for inactive states.
 */
[[nodiscard]] ErrorVector process_noise_density(const LinearizationPoint& point,
                                                const ErrorModelConfig& config);

/**
 * @brief Discrete process noise over an interval by the trapezoidal rule,
 *        Q_d = ½ (Φ Q Φᵀ + Q) Δt (Groves 2013 eq. 3.46 in its symmetric form).
 */
[[nodiscard]] ErrorMatrix discrete_process_noise(const ErrorMatrix& phi,
                                                 const ErrorVector& q_density, double dt_s);

/**
 * @brief Φ = I + A + A²/2 + A³/6 (Horner's rule, sparse A = F̄Δt): the
 *        transition of one covariance interval.
 */
[[nodiscard]] ErrorMatrix transition_third_order(const ErrorMatrix& a);

/// Which entries of an error-state matrix can be non-zero.
using ErrorPattern = Eigen::Matrix<bool, kNumErrorStates, kNumErrorStates>;

/**
 * @brief The entries of Φ that can be non-zero for this configuration, over
 *        any number of intervals: the transitive closure of the pattern of
 *        I + F (Φ is a power series in F and a product of such over the
 *        intervals, so its support is the states reachable through F).
 *        F's pattern is the union over three generic linearization points
 *        (every coordinate, velocity and force component non-zero, C a
 *        generic rotation), so no entry is zero by coincidence. Outside it Φ
 *        is exactly zero: the RTS smoother stores only these entries.
 */
[[nodiscard]] ErrorPattern transition_pattern(const ErrorModelConfig& config);

/**
 * @brief Discrete propagation of the auxiliary nominal over an interval with
 *        the auxiliary block of Φ (the processes' deterministic part), so that
 *        the error prior stays zero in closed loop.
 */
[[nodiscard]] AuxiliaryState propagate_auxiliary(const AuxiliaryState& aux,
                                                 const ErrorMatrix& phi);

}  // namespace strapgrav
