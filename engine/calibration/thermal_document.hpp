/**
 * @file thermal_document.hpp
 * @brief The thermal calibration (engine/calibration/calibration_thermal.hpp)
 *        as the payload of a calibration document
 *        (engine/calibration/calibration.hpp): polynomials, their σ, the
 *        individual fits and the repeatability, in document units.
 */
#pragma once

#include <nlohmann/json.hpp>

#include "engine/calibration/calibration_thermal.hpp"
#include "engine/formats/json_reader.hpp"

namespace strapgrav {

/// The calibration as a document payload (parameters in document units, see calibration.hpp).
[[nodiscard]] nlohmann::json to_json(const ThermalCalibration& t);
/// Reads what to_json(ThermalCalibration) writes (strict). @throws InputError
[[nodiscard]] ThermalCalibration thermal_calibration_from_json(JsonObject& o);

}  // namespace strapgrav