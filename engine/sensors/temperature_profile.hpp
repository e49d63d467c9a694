/**
 * @file temperature_profile.hpp
 * @brief The sensor temperature profile of a flight (warm-up after
 *        power-on and a slow drift) that drives the thermal terms of the
 *        IMU error model, and its JSON form.
 */
#pragma once

#include <limits>
#include <vector>
#include <nlohmann/json.hpp>

#include "engine/formats/json_reader.hpp"

namespace strapgrav {

/**
 * @brief Sensor temperature over the flight: a first-order warm-up from the
 *        ambient to the operating temperature after power-on, optionally
 *        with an extra slow linear change (e.g. cabin or altitude cooling)
 *        and a cabin table (hot parking, cooling in the climb, the cabin's
 *        swings on the lines).
 *
 *   T(t) = ambient_c                                           for t < power_on_s
 *   T(t) = ambient_c + (operating_c − ambient_c)·(1 − e^{−(t − power_on_s)/warmup_tau_s})
 *          + drift_c_per_h·clamp(t − drift_start_s, 0, drift_end_s − drift_start_s)/3600
 *          + C(t)
 *
 * C(t): the cabin's change of the sensor temperature, linear between the
 * points (cabin_t_s[i], cabin_c[i]), held at the end values outside them,
 * 0 without a table. A crew's IMU sits in a cabin that is hot on the apron,
 * cools by 10–20 °C in the climb and swings by a few °C on the lines; the
 * sensor follows it behind its housing, so the table is the sensor's side.
 *
 * Times t relative to the scenario start, s.
 *
 * JSON keys (all optional, strict): ambient_c, operating_c (°C),
 * warmup_tau_s (> 0), power_on_s, drift_c_per_h (°C/h), drift_start_s,
 * drift_end_s (s; absent = no end), cabin_t_s (s, strictly increasing),
 * cabin_c (°C, as many as cabin_t_s).
 */
struct TemperatureProfileSpec {
  double ambient_c = 15.0;      ///< temperature before power-on, °C
  double operating_c = 35.0;    ///< temperature approached after warm-up, °C
  double warmup_tau_s = 5400.0; ///< time constant of the warm-up, s
  double power_on_s = -1800.0;  ///< power-on time relative to the scenario start, s
  double drift_c_per_h = 0.0;   ///< extra linear change, °C/h
  double drift_start_s = 0.0;   ///< start of the extra change, s
  double drift_end_s = std::numeric_limits<double>::infinity();  ///< its end, s
  std::vector<double> cabin_t_s;  ///< times of the cabin table, s, strictly increasing
  std::vector<double> cabin_c;    ///< the cabin's change of the sensor temperature there, °C
};

/// Sensor temperature at t_rel_s (relative to the scenario start), °C.
[[nodiscard]] double sensor_temperature_c(const TemperatureProfileSpec& s, double t_rel_s);

/// Reads a TemperatureProfileSpec (strict; calls o.finish()).
/// @throws InputError naming the field path
[[nodiscard]] TemperatureProfileSpec temperature_profile_spec_from_json(JsonObject& o);

/// The spec as JSON (round-trips; drift_end_s omitted when infinite).
[[nodiscard]] nlohmann::json to_json(const TemperatureProfileSpec& s);

}  // namespace strapgrav
