/**
 * @file gnss_observation.hpp
 * @brief The GNSS measurement model of the error state: the antenna position
 *        and velocity with the lever arm (observation matrices H and the
 *        predicted measurements).
 */
#pragma once

#include <Eigen/Core>

#include "engine/core/types.hpp"
#include "engine/nav/error_state.hpp"

namespace strapgrav {

/**
 * @brief GNSS position observation matrix for a lever arm l_b (IMU reference
 *        point → antenna, body FRD): δr_a = δr − [l_n×] ψ, l_n = C_b^n l_b.
 *
 * The sign of the ψ column is the one these error definitions give (verified
 * by perturbation in tests/unit/nav/test_error_state_model.cpp); METHODS.md's
 * +[l_n×] belongs to the φ-angle convention Ĉ = (I − [φ×])C.
 */
[[nodiscard]] ObservationMatrix3 observation_position(const NavState& nav,
                                                      const Eigen::Vector3d& lever_b_m);

/**
 * @brief GNSS velocity observation matrix: the antenna's earth-relative
 *        velocity v_a = v + C_b^n(ω_ib^b × l_b) − ω_ie^n × (C_b^n l_b) gives
 *        δv_a = δv + (−[(C Ω_ib l_b)×] + [ω_ie×][l_n×]) ψ + C_b^n [l_b×] δb_ω
 *        (METHODS.md's H_velocity plus the small Earth-rate term).
 * @param omega_ib_b_radps bias-corrected angular rate ω̂_ib^b at the epoch
 */
[[nodiscard]] ObservationMatrix3 observation_velocity(const NavState& nav,
                                                      const Eigen::Vector3d& omega_ib_b_radps,
                                                      const Eigen::Vector3d& lever_b_m);

/// Antenna velocity predicted from the state (formula of observation_velocity), NED.
[[nodiscard]] Eigen::Vector3d antenna_velocity(const NavState& nav,
                                               const Eigen::Vector3d& omega_ib_b_radps,
                                               const Eigen::Vector3d& lever_b_m);

/**
 * @brief Position residual y = predicted − measured antenna position, NED
 *        metres at the nominal point: y = C_b^n l_b − (fix − nav) with the
 *        exact ECEF offset; y ≈ H_position δx + noise.
 */
[[nodiscard]] Eigen::Vector3d antenna_position_residual(const NavState& nav,
                                                        const Eigen::Vector3d& lever_b_m,
                                                        const GnssFix& fix);

}  // namespace strapgrav
