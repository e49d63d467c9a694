/**
 * @file lut_document.hpp
 * @brief The look-up table (engine/calibration/lookup_table.hpp) as the
 *        payload of a calibration document (engine/calibration/calibration.hpp):
 *        grids in document units (µg, °/h, axes in °C, deg, m/s²), the
 *        deflection estimate and the build options.
 */
#pragma once

#include <nlohmann/json.hpp>

#include "engine/calibration/lookup_table.hpp"
#include "engine/formats/json_reader.hpp"

namespace strapgrav {

/// The table as a document payload (see calibration.hpp).
[[nodiscard]] nlohmann::json to_json(const LookupTable& t);
/// Reads what to_json(LookupTable) writes (strict). @throws InputError
[[nodiscard]] LookupTable lookup_table_from_json(JsonObject& o);

}  // namespace strapgrav
