/**
 * @file dem_geotiff.hpp
 * @brief The GeoTIFF reader behind read_dem_file, and the no-data check the
 *        readers share.
 */
#pragma once

#include <string>

#include "engine/terrain/dem_grid.hpp"

namespace strapgrav::detail {

/// Reads a single-band geographic GeoTIFF (strips or tiles; 8–64-bit
/// integer or float samples) into a DemGrid.
/// @throws InputError naming the file and what is wrong
[[nodiscard]] DemGrid read_geotiff(const std::string& path);

/// Refuses a grid with cells equal to `nodata` (NaN: none declared) or not finite.
/// @throws InputError naming g.source, the count and the first such cell's lat/lon
void refuse_nodata(const DemGrid& g, double nodata);

}  // namespace strapgrav::detail
