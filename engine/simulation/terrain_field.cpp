// The simulator's synthetic terrain: its spec, its DEM, its RTM field.
#include "engine/simulation/terrain_field.hpp"

#include <cmath>
#include <random>

#include "engine/core/units.hpp"
#include "engine/earth/earth.hpp"

namespace strapgrav {

namespace {
/// Uniform [0, 1) from 53 bits, the same on every platform (unlike std::uniform_real_distribution).
double uniform01(std::mt19937_64& eng) { return static_cast<double>(eng() >> 11) * 0x1.0p-53; }
}  // namespace

SyntheticTerrainSpec synthetic_terrain_spec_from_json(JsonObject& o) {
  SyntheticTerrainSpec s;
  s.enabled = o.boolean_or("enabled", s.enabled);
  s.peaks = static_cast<int>(o.integer_or("peaks", s.peaks, 0, 100000));
  s.peak_min_m = o.number_or("peak_min_m", s.peak_min_m, 0.0, 9000.0);
  s.peak_max_m = o.number_or("peak_max_m", s.peak_max_m, s.peak_min_m, 9000.0);
  s.width_min_km = o.number_or("width_min_km", s.width_min_km, 0.1, 100.0);
  s.width_max_km = o.number_or("width_max_km", s.width_max_km, s.width_min_km, 100.0);
  s.base_m = o.number_or("base_m", s.base_m, -500.0, 9000.0);
  s.seed = static_cast<unsigned>(o.integer_or("seed", s.seed, 0, 4294967295L));
  s.spacing_arcsec = o.number_or("spacing_arcsec", s.spacing_arcsec, 1.0, 600.0);
  s.radius_km = o.number_or("radius_km", s.radius_km, 1.0, 300.0);
  s.reference_arcmin = o.number_or("reference_arcmin", s.reference_arcmin, 1.0, 600.0);
  s.density_kg_m3 = o.number_or("density_kg_m3", s.density_kg_m3, 100.0, 10000.0);
  o.finish();
  return s;
}

nlohmann::json to_json(const SyntheticTerrainSpec& s) {
  return {{"enabled", s.enabled},       {"peaks", s.peaks},
          {"peak_min_m", s.peak_min_m}, {"peak_max_m", s.peak_max_m},
          {"width_min_km", s.width_min_km}, {"width_max_km", s.width_max_km},
          {"base_m", s.base_m},         {"seed", s.seed},
          {"spacing_arcsec", s.spacing_arcsec}, {"radius_km", s.radius_km},
          {"reference_arcmin", s.reference_arcmin}, {"density_kg_m3", s.density_kg_m3}};
}

DemGrid synthetic_terrain_dem(const SyntheticTerrainSpec& s, double lat0_deg, double lon0_deg, double extent_km) {
  const earth::Radii r = earth::radii(lat0_deg * kDeg_rad);
  const double m_lat = r.meridian_m * kDeg_rad, m_lon = r.prime_vertical_m * std::cos(lat0_deg * kDeg_rad) * kDeg_rad;
  const double half_m = 0.5 * extent_km * 1e3 + s.radius_km * 1e3;
  DemGrid g;
  g.source = "synthetic terrain (scenario gravity_field.terrain)";
  g.dlat_deg = g.dlon_deg = s.spacing_arcsec / 3600.0;
  g.rows = static_cast<int>(std::ceil(2.0 * half_m / m_lat / g.dlat_deg));
  g.cols = static_cast<int>(std::ceil(2.0 * half_m / m_lon / g.dlon_deg));
  g.south_deg = lat0_deg - 0.5 * g.rows * g.dlat_deg;
  g.west_deg = lon0_deg - 0.5 * g.cols * g.dlon_deg;
  struct Peak { double north_m, east_m, height_m, inv_2s2; };
  std::vector<Peak> peaks;
  std::mt19937_64 eng(s.seed);
  for (int k = 0; k < s.peaks; ++k) {
    const double n = (2.0 * uniform01(eng) - 1.0) * half_m, e = (2.0 * uniform01(eng) - 1.0) * half_m;
    const double h = s.peak_min_m + (s.peak_max_m - s.peak_min_m) * uniform01(eng);
    const double w = 1e3 * (s.width_min_km + (s.width_max_km - s.width_min_km) * uniform01(eng));
    peaks.push_back({n, e, h, 1.0 / (2.0 * w * w)});
  }
  g.height_m.assign(static_cast<std::size_t>(g.rows) * g.cols, s.base_m);
  for (int row = 0; row < g.rows; ++row) {
    const double n = (g.lat_centre_deg(row) - lat0_deg) * m_lat;
    for (int col = 0; col < g.cols; ++col) {
      const double e = (g.lon_centre_deg(col) - lon0_deg) * m_lon;
      double h = 0.0;
      for (const Peak& p : peaks) {
        const double d2 = (n - p.north_m) * (n - p.north_m) + (e - p.east_m) * (e - p.east_m);
        if (d2 * p.inv_2s2 < 30.0) h += p.height_m * std::exp(-d2 * p.inv_2s2);  // beyond ~7.7 σ: < 1e-13
      }
      g.height_m[static_cast<std::size_t>(row) * g.cols + col] += h;
    }
  }
  return g;
}

Eigen::Vector3d TerrainField::disturbance_ned(double lat_rad, double lon_rad, double h_m) const {
  return model_.effect_mgal(lat_rad / kDeg_rad, lon_rad / kDeg_rad, h_m) * kMgal_mps2;
}

}  // namespace strapgrav
