/**
 * @file dem_file.hpp
 * @brief Reading a digital elevation model: GeoTIFF (libtiff + libgeotiff)
 *        and ESRI ASCII grids, in geographic coordinates only.
 *
 * The format is told by content (the TIFF byte-order mark, the "ncols"
 * header of an ESRI grid). A projected GeoTIFF (GTModelTypeGeoKey not
 * geographic) or an ESRI grid with a projected .prj beside it or with
 * coordinates outside ±180°/±90° is refused naming the file. Cells holding
 * the no-data value are refused too (the RTM needs every height). GMT/netCDF
 * grids are refused with a message: GDAL, the reader of them the issue
 * expected, cannot be installed from Debian 12 beside libboost1.81-dev (its
 * libkml-dev needs libboost1.74-dev), so this build reads the two formats it
 * can; convert a netCDF grid to an ESRI ASCII grid with GMT (installed):
 * `gmt grdconvert in.nc out.asc=ef`.
 *
 * Pixel-is-point rasters (GeoTIFF RasterPixelIsPoint, ESRI xllcenter) are
 * turned into cells centred on the points.
 */
#pragma once

#include <string>

#include "engine/terrain/dem_grid.hpp"

namespace strapgrav {

/**
 * @brief Reads a DEM file (GeoTIFF or ESRI ASCII grid); heights in metres.
 * @throws InputError naming the file (and line or tag) when it cannot be read
 *         or is not a geographic grid
 */
[[nodiscard]] DemGrid read_dem_file(const std::string& path);

/// Writes `g` as an ESRI ASCII grid (cell-registered, xllcorner), for tests and conversions.
void write_esri_ascii_grid(const DemGrid& g, const std::string& path);

}  // namespace strapgrav
