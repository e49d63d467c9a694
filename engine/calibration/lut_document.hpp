/**
 * @file lut_document.hpp
 * @brief The look-up table (engine/calibration/lookup_table.hpp) as the
 *        payload of a calibration document (engine/calibration/calibration.hpp):
 *        grids in document units (µg, °/h, axes in °C, deg, m/s²), the
 *        deflection estimate and the build options; and, when the table
 *        was built from two or more oven set points, its temperature
 *        layers ("temperature_layers": temp_c, time_s, white_sigma_ug per
 *        layer; node_temp_c; level_z_weights, nodes × layers row-major,
 *        each row summing to 1), which older documents do not have.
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
