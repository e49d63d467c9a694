// Block means, the moving-average reference surface and the coverage check
// of a geographic height grid.
#include "engine/terrain/dem_grid.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "engine/core/error.hpp"

namespace strapgrav {

DemGrid block_mean(const DemGrid& g, double target_deg) {
  const int n = static_cast<int>(std::lround(target_deg / g.dlat_deg));
  if (n <= 1) return g;
  DemGrid out = g;
  out.rows = g.rows / n;
  out.cols = g.cols / n;
  out.dlat_deg = g.dlat_deg * n;
  out.dlon_deg = g.dlon_deg * n;
  out.height_m.assign(static_cast<std::size_t>(out.rows) * out.cols, 0.0);
  for (int r = 0; r < out.rows; ++r)
    for (int c = 0; c < out.cols; ++c) {
      double s = 0.0;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) s += g.at(r * n + i, c * n + j);
      out.height_m[static_cast<std::size_t>(r) * out.cols + c] = s / (n * n);
    }
  return out;
}

DemGrid moving_average(const DemGrid& g, double window_deg) {
  const int half_r = std::max(0, static_cast<int>(std::lround(0.5 * window_deg / g.dlat_deg - 0.5)));
  const int half_c = std::max(0, static_cast<int>(std::lround(0.5 * window_deg / g.dlon_deg - 0.5)));
  // Summed-area table with a zero row and column in front.
  const std::size_t w = static_cast<std::size_t>(g.cols) + 1;
  std::vector<double> sat(w * (static_cast<std::size_t>(g.rows) + 1), 0.0);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c)
      sat[(r + 1) * w + c + 1] = g.at(r, c) + sat[r * w + c + 1] + sat[(r + 1) * w + c] - sat[r * w + c];
  DemGrid out = g;
  for (int r = 0; r < g.rows; ++r) {
    const int r0 = std::max(0, r - half_r), r1 = std::min(g.rows, r + half_r + 1);
    for (int c = 0; c < g.cols; ++c) {
      const int c0 = std::max(0, c - half_c), c1 = std::min(g.cols, c + half_c + 1);
      const double s = sat[r1 * w + c1] - sat[r0 * w + c1] - sat[r1 * w + c0] + sat[r0 * w + c0];
      out.height_m[static_cast<std::size_t>(r) * g.cols + c] = s / ((r1 - r0) * (c1 - c0));
    }
  }
  return out;
}

void require_covers(const DemGrid& g, const GeoBox& need) {
  // A margin of a thousandth of a cell for the rounding of corner coordinates.
  const double eps_lat = 1e-3 * g.dlat_deg, eps_lon = 1e-3 * g.dlon_deg;
  if (need.south_deg >= g.south_deg - eps_lat && need.north_deg <= g.north_deg() + eps_lat &&
      need.west_deg >= g.west_deg - eps_lon && need.east_deg <= g.east_deg() + eps_lon)
    return;
  std::ostringstream m;
  m << std::fixed << std::setprecision(4) << "the DEM covers lat " << g.south_deg << ".." << g.north_deg() << ", lon "
    << g.west_deg << ".." << g.east_deg() << " but the points and the integration radius need lat " << need.south_deg
    << ".." << need.north_deg << ", lon " << need.west_deg << ".." << need.east_deg << "; uncovered:";
  if (need.south_deg < g.south_deg - eps_lat) m << " lat " << need.south_deg << ".." << std::min(g.south_deg, need.north_deg) << " (south)";
  if (need.north_deg > g.north_deg() + eps_lat) m << " lat " << std::max(g.north_deg(), need.south_deg) << ".." << need.north_deg << " (north)";
  if (need.west_deg < g.west_deg - eps_lon) m << " lon " << need.west_deg << ".." << std::min(g.west_deg, need.east_deg) << " (west)";
  if (need.east_deg > g.east_deg() + eps_lon) m << " lon " << std::max(g.east_deg(), need.west_deg) << ".." << need.east_deg << " (east)";
  throw InputError(g.source, m.str());
}

}  // namespace strapgrav
