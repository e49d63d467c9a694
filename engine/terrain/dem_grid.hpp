/**
 * @file dem_grid.hpp
 * @brief A digital elevation model on a geographic grid (cell-registered,
 *        constant spacing in latitude and longitude), its block means, its
 *        moving-average reference surface and the check that it covers an
 *        area.
 */
#pragma once

#include <string>
#include <vector>

namespace strapgrav {

/// Heights on a geographic grid. Cell (r, c) spans latitudes
/// [south + r·dlat, south + (r+1)·dlat] and longitudes [west + c·dlon, …];
/// row 0 is the southernmost.
struct DemGrid {
  std::string source;            ///< where it came from (file name), for errors
  double south_deg = 0.0;        ///< southern edge of row 0, deg
  double west_deg = 0.0;         ///< western edge of column 0, deg
  double dlat_deg = 0.0;         ///< cell height, deg
  double dlon_deg = 0.0;         ///< cell width, deg
  int rows = 0;                  ///< cells north–south
  int cols = 0;                  ///< cells west–east
  std::vector<double> height_m;  ///< rows·cols heights, row-major, m

  /// The height of cell (r, c), m.
  [[nodiscard]] double at(int r, int c) const { return height_m[static_cast<std::size_t>(r) * cols + c]; }
  /// Latitude of the centre of row r, deg.
  [[nodiscard]] double lat_centre_deg(double r) const { return south_deg + (r + 0.5) * dlat_deg; }
  /// Longitude of the centre of column c, deg.
  [[nodiscard]] double lon_centre_deg(double c) const { return west_deg + (c + 0.5) * dlon_deg; }
  /// Northern edge, deg.
  [[nodiscard]] double north_deg() const { return south_deg + rows * dlat_deg; }
  /// Eastern edge, deg.
  [[nodiscard]] double east_deg() const { return west_deg + cols * dlon_deg; }
};

/// A latitude/longitude box, deg.
struct GeoBox {
  double south_deg, north_deg;  ///< latitude range, deg
  double west_deg, east_deg;    ///< longitude range, deg
};

/**
 * @brief The grid averaged over blocks of n × n cells, n = round(target /
 *        spacing) (a DEM finer than the RTM's fine resolution is brought to
 *        it; n ≤ 1 returns the grid unchanged). Partial blocks at the north
 *        and east edges are dropped, so every cell is a full mean.
 */
[[nodiscard]] DemGrid block_mean(const DemGrid& g, double target_deg);

/**
 * @brief The reference surface of the residual terrain model: the moving
 *        average of the heights over a window of window_deg × window_deg
 *        centred on each cell (Forsberg 1984, "A study of terrain reductions,
 *        density anomalies and geophysical inversion methods in gravity field
 *        modelling", OSU report 355, §4: the RTM reference is a smooth mean
 *        surface of the resolution of the global model; a moving average
 *        rather than block means, whose steps at the block edges would put
 *        spurious walls of mass into the residual). Near the grid's edges the
 *        window is truncated to the cells that exist. O(cells) by a
 *        summed-area table.
 */
[[nodiscard]] DemGrid moving_average(const DemGrid& g, double window_deg);

/**
 * @brief Refuses a grid that does not cover `need`.
 * @throws InputError naming g.source and the part of `need` outside the grid
 */
void require_covers(const DemGrid& g, const GeoBox& need);

}  // namespace strapgrav
