/**
 * @file terrain_fixture.hpp
 * @brief Synthetic DEMs for the terrain tests: a deterministic rough terrain
 *        (peaks of 2–3 km on a rolling base) and a flat one; the RTM
 *        settings the tests vary.
 */
#pragma once

#include <cmath>
#include <string>

#include "engine/terrain/dem_grid.hpp"
#include "engine/terrain/rtm_model.hpp"

namespace strapgrav::test {

/// A rows × cols grid of `spacing_arcsec` with south-west corner (south, west),
/// heights from `height(lat_deg, lon_deg)`.
template <class F>
DemGrid make_grid(double south_deg, double west_deg, double spacing_arcsec, int rows, int cols, F height) {
  DemGrid g;
  g.source = "synthetic.dem";
  g.south_deg = south_deg;
  g.west_deg = west_deg;
  g.dlat_deg = g.dlon_deg = spacing_arcsec / 3600.0;
  g.rows = rows;
  g.cols = cols;
  g.height_m.resize(static_cast<std::size_t>(rows) * cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) g.height_m[static_cast<std::size_t>(r) * cols + c] = height(g.lat_centre_deg(r), g.lon_centre_deg(c));
  return g;
}

/// Rough terrain: Gaussian peaks of 2–3 km (half-widths 2–6 km) on a base
/// of 800 m with ridges; deterministic in (lat, lon).
inline double rough_height_m(double lat_deg, double lon_deg) {
  double h = 800.0 + 300.0 * std::sin(lat_deg * 40.0) * std::cos(lon_deg * 33.0);
  for (int k = 0; k < 24; ++k) {
    const double plat = 46.05 + 0.9 * std::fmod(k * 0.618034, 1.0), plon = 10.05 + 0.9 * std::fmod(k * 0.414214 + 0.3, 1.0);
    const double amp = 1200.0 + 700.0 * std::fmod(k * 0.7548777, 1.0), w_km = 2.0 + 4.0 * std::fmod(k * 0.5698403, 1.0);
    const double dn = (lat_deg - plat) * 111.2, de = (lon_deg - plon) * 111.2 * std::cos(46.5 * M_PI / 180.0);
    h += amp * std::exp(-(dn * dn + de * de) / (2.0 * w_km * w_km));
  }
  return h;
}

/// The rough terrain on 46..47 N, 10..11 E at 15″ (240 × 240 cells).
inline DemGrid rough_dem() { return make_grid(46.0, 10.0, 15.0, 240, 240, rough_height_m); }

/// The RTM settings with an integration radius of `radius_km` and a
/// reference surface of `reference_arcmin` (the others their defaults).
inline RtmSettings rtm_settings(double radius_km, double reference_arcmin = RtmSettings{}.reference_arcmin) {
  RtmSettings s;
  s.radius_km = radius_km;
  s.reference_arcmin = reference_arcmin;
  return s;
}

}  // namespace strapgrav::test
