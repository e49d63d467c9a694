/**
 * @file turn_on_bias.hpp
 * @brief Turn-on to turn-on bias repeatability of an IMU: each power-on of
 *        the same instrument starts with other biases, scattered around the
 *        instrument's nominal (factory-residual) biases. The flight
 *        simulator's error model (imu_error_generator.hpp) holds one fixed
 *        turn-on bias per scenario; a campaign of several flights draws one
 *        per flight with this (engine/simulation/campaign_scenario.hpp).
 */
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>

#include "engine/formats/json_reader.hpp"
#include "engine/sensors/imu_error_spec.hpp"

namespace strapgrav {

/**
 * @brief 1-σ scatter of the turn-on biases between power-ons, per axis.
 *
 * Defaults: 5 µg and 0.001 °/h, a fraction of the navigation-grade
 * profile's fixed residuals (15–20 µg, 0.002–0.003 °/h; the Honeywell HG9900
 * data sheet gives 25 µg and 0.003 °/h as the whole bias): a constant bias
 * is found again at every pre-flight static period (the parking-position
 * reference gravity pins the vertical one), so its repeatability matters
 * little for gravity (METHODS.md: "constant accelerometer biases hardly
 * matter"), but a lab calibration does not remove it.
 *
 * JSON keys (strict, optional): accel_ug, gyro_deg_per_h (≥ 0).
 */
struct TurnOnBiasSpread {
  double accel_ug = 5.0;          ///< accelerometer turn-on scatter, µg (1 µg = 1e-6 g0)
  double gyro_deg_per_h = 0.001;  ///< gyro turn-on scatter, °/h
};

/// Reads a TurnOnBiasSpread (strict; calls o.finish()). @throws InputError naming the field
[[nodiscard]] TurnOnBiasSpread turn_on_bias_spread_from_json(JsonObject& o);

/// The spread as JSON (round-trips).
[[nodiscard]] nlohmann::json to_json(const TurnOnBiasSpread& s);

/**
 * @brief The IMU of one power-on: `nominal` with each turn-on bias moved by
 *        an N(0, σ²) draw of the spread (the same numbers on every platform,
 *        from `seed` alone). An ideal IMU or a zero spread is returned as it is.
 */
[[nodiscard]] ImuErrorSpec draw_turn_on_biases(const ImuErrorSpec& nominal, const TurnOnBiasSpread& spread,
                                               std::uint64_t seed);

}  // namespace strapgrav
