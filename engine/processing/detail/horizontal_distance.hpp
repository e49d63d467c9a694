/**
 * @file horizontal_distance.hpp
 * @brief The horizontal distance between two positions, as the processing
 *        measures it: which reference applies to a parking position, whether
 *        two parking periods are at one position, the length of a line.
 */
#pragma once

namespace strapgrav::detail {

/// Horizontal distance between two positions on the ellipsoid (degrees),
/// m: the north-east part of earth::ned_offset() at zero height.
[[nodiscard]] double horizontal_distance_m(double lat0_deg, double lon0_deg, double lat1_deg, double lon1_deg);

}  // namespace strapgrav::detail
