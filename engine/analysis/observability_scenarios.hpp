/**
 * @file observability_scenarios.hpp
 * @brief The four basic flight scenarios S1–S4 of the system analysis
 *        (METHODS.md, "System analysis") as concrete trajectories: the
 *        nominal states, specific forces and angular rates at which the
 *        filter's error model (engine/error_state_model.hpp) is linearized.
 *
 * ## The set-up (defaults of ScenarioSetup)
 * Latitude 50°, height 3000 m, 100 m/s on a northward track, epochs every
 * dt = 1 s over a 200 s window (t = 0, 1, …, 200 s: 201 epochs).
 *
 * | scenario | attitude | specific force f^n (NED) |
 * |---|---|---|
 * | S1 | level, heading north | (0, 0, −g) exactly |
 * | S2 | roll, pitch and heading oscillating | (0, 0, −g) exactly |
 * | S3 | level, heading north | (a(t), 0, −g), a(t) = a_max·t/T |
 * | S4 | S2's attitude | S3's force |
 *
 * with g = γ_D(φ₀, h₀) > 0 the down component of WGS84 normal gravity at the
 * start point (GeographicLib), a_max = 0.5 m/s² and T the window length.
 *
 * The oscillating attitude of S2/S4 is, with A = 10°,
 * ```
 * roll(t) = A sin(2π t/T_r),  pitch(t) = A sin(2π t/T_p),  heading(t) = A sin(2π t/T_y)
 * ```
 * with the mutually incommensurate periods T_r = 60 s, T_p = 60·(1+√5)/2 s
 * ≈ 97.1 s and T_y = 60·√5 s ≈ 134.2 s (their ratios are irrational, so the
 * three angles never repeat together). The heading oscillates about north
 * while the track stays north (a crab angle); "no horizontal specific force"
 * means f^n has zero N and E components — the body-frame force
 * f_b = (C_b^n)ᵀ f^n then varies with the attitude.
 *
 * The nominal velocity is northward, v_N(t) = v₀ + ∫₀ᵗ a dt (so it rises from
 * 100 to 150 m/s in S3/S4: the along-track force is the along-track
 * acceleration), v_E = v_D = 0, and the latitude follows the track,
 * φ(t) = φ₀ + ∫ v_N/(M+h) dt (trapezoidal). The specific force is taken
 * exactly as METHODS.md prescribes; the Coriolis and transport-rate parts a
 * fully consistent trajectory would add to it (≈ 10⁻² m/s²) are left out on
 * purpose, so that S1 has no horizontal force at all.
 *
 * The body angular rate ω_ib^b = ω_nb^b + (C_b^n)ᵀ(ω_ie^n + ω_en^n), with
 * ω_nb^b from the Z-Y-X Euler-angle rates (p = φ̇ − ψ̇ sinθ,
 * q = θ̇ cosφ + ψ̇ sinφ cosθ, r = −θ̇ sinφ + ψ̇ cosφ cosθ; Titterton & Weston
 * 2004, ch. 3), is provided for the lever-arm term of the velocity observation.
 */
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "engine/nav/error_state_model.hpp"
#include "engine/core/types.hpp"

namespace strapgrav {

/// The four basic flight scenarios of the system analysis.
enum class ObservabilityScenario {
  kS1,  ///< no attitude changes, no horizontal specific force
  kS2,  ///< attitude changes only
  kS3,  ///< horizontal (along-track) specific force only
  kS4,  ///< both
};

/// All four scenarios, in order.
inline constexpr ObservabilityScenario kAllObservabilityScenarios[] = {
    ObservabilityScenario::kS1, ObservabilityScenario::kS2, ObservabilityScenario::kS3,
    ObservabilityScenario::kS4};

/// "S1" … "S4".
[[nodiscard]] std::string_view scenario_name(ObservabilityScenario s);

/// One-line description of a scenario (attitude and specific force).
[[nodiscard]] std::string_view scenario_description(ObservabilityScenario s);

/**
 * @brief Parses "S1" … "S4" (case-insensitive).
 * @throws std::invalid_argument naming the accepted values otherwise
 */
[[nodiscard]] ObservabilityScenario parse_scenario(std::string_view text);

/**
 * @brief Parameters of the study set-up (defaults: METHODS.md).
 */
struct ScenarioSetup {
  /// Default start latitude, degrees.
  static constexpr double kDefaultLatitude_deg = 50.0;
  /// Default height, m.
  static constexpr double kDefaultHeight_m = 3000.0;
  /// Default initial ground speed (northward), m/s.
  static constexpr double kDefaultSpeed_mps = 100.0;
  /// Default epoch interval, s.
  static constexpr double kDefaultInterval_s = 1.0;
  /// Default window, s.
  static constexpr double kDefaultWindow_s = 200.0;
  /// Default amplitude of the roll, pitch and heading oscillations, degrees.
  static constexpr double kDefaultAttitudeAmplitude_deg = 10.0;
  /// Default final along-track specific force of S3/S4, m/s².
  static constexpr double kDefaultFinalForce_mps2 = 0.5;

  double lat_deg = kDefaultLatitude_deg;          ///< start latitude φ₀, degrees
  double lon_deg = 0.0;                           ///< longitude, degrees
  double h_m = kDefaultHeight_m;                  ///< ellipsoidal height h₀ (constant), m
  double speed_mps = kDefaultSpeed_mps;           ///< initial northward speed v₀, m/s
  double dt_s = kDefaultInterval_s;               ///< epoch interval dt, s
  double window_s = kDefaultWindow_s;             ///< window length T, s
  /// Amplitude A of the roll, pitch and heading oscillations (S2, S4), degrees.
  double attitude_amplitude_deg = kDefaultAttitudeAmplitude_deg;
  /// Periods (T_r, T_p, T_y) of roll, pitch and heading (S2, S4), s.
  Eigen::Vector3d attitude_periods_s = default_attitude_periods();
  /// Along-track specific force a_max reached at the end of the window (S3, S4), m/s².
  double final_force_mps2 = kDefaultFinalForce_mps2;

  /// The default periods (60, 60·(1+√5)/2, 60·√5) s.
  [[nodiscard]] static Eigen::Vector3d default_attitude_periods();

  /// Number of epochs, round(T/dt) + 1.
  [[nodiscard]] int epochs() const;

  /// Throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/**
 * @brief One epoch of a scenario trajectory.
 */
struct ScenarioEpoch {
  /// Nominal navigation state (time from 0, position, velocity, attitude).
  NavState nav{};
  /// Specific force C_b^n f_b in NED, exactly as the scenario prescribes, m/s².
  Eigen::Vector3d f_ned_mps2 = Eigen::Vector3d::Zero();
  /// Specific force in the body frame, (C_b^n)ᵀ f^n, m/s².
  Eigen::Vector3d f_b_mps2 = Eigen::Vector3d::Zero();
  /// Body angular rate ω_ib^b, rad/s.
  Eigen::Vector3d omega_ib_b_radps = Eigen::Vector3d::Zero();
};

/**
 * @brief The trajectory of a scenario: setup.epochs() epochs at t = k·dt.
 * @throws std::invalid_argument on an invalid setup
 */
[[nodiscard]] std::vector<ScenarioEpoch> scenario_trajectory(ObservabilityScenario scenario,
                                                            const ScenarioSetup& setup);

/**
 * @brief The linearization point of an epoch for system_matrix(): that of
 *        linearization_point(nav, f_b), with the NED specific force replaced by
 *        the scenario's exact f^n (so that its zero components stay exactly
 *        zero, not 10⁻¹⁶ g after the round trip through the body frame).
 */
[[nodiscard]] LinearizationPoint scenario_linearization_point(const ScenarioEpoch& epoch);

}  // namespace strapgrav
