/**
 * @file axis_names.hpp
 * @brief The body axis names of the sensor JSON keys ("x", "y", "z").
 */
#pragma once

namespace strapgrav::detail {

/// Key of each body axis in the per-axis JSON objects of the sensor models.
inline constexpr const char* kAxisNames[3] = {"x", "y", "z"};

}  // namespace strapgrav::detail
