/**
 * @file document_json.hpp
 * @brief JSON helpers shared by the payloads of the calibration documents
 *        (BSC/BSSC, thermal, look-up table) and the document itself.
 */
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/formats/json_reader.hpp"

namespace strapgrav::detail {

/// A number or null (NaN) as JSON.
[[nodiscard]] nlohmann::json num_or_null(double v);
/// Reads a number or null (NaN); an absent key reads as NaN.
[[nodiscard]] double number_or_null(JsonObject& o, const std::string& key);
/// Reads a number or null (NaN); the key is required.
[[nodiscard]] double required_number_or_null(JsonObject& o, const std::string& key);
/// The first three values of v (at least three) as a vector.
[[nodiscard]] Eigen::Vector3d vec3(const std::vector<double>& v);

}  // namespace strapgrav::detail
