// The RTM reduction of a flight: its config and the lattice-cached effect.
#include "engine/processing/rtm_reduction.hpp"

#include <algorithm>
#include <filesystem>
#include <limits>

#include "engine/core/error.hpp"
#include "engine/core/units.hpp"
#include "engine/formats/atomic_file.hpp"
#include "engine/formats/dem_file.hpp"
#include <fstream>
#include <sstream>

namespace strapgrav {

RtmConfig rtm_config_from_json(JsonObject& o, const std::string& base_dir) {
  RtmConfig c;
  const std::string given = o.string("dem");
  if (given.empty()) o.fail("dem", "empty: the path of a DEM (GeoTIFF or ESRI ASCII grid)");
  const std::filesystem::path p(given);
  c.dem = (p.is_relative() && !base_dir.empty()) ? (std::filesystem::path(base_dir) / p).string() : given;
  if (!std::filesystem::exists(c.dem)) o.fail("dem", "no such file: " + c.dem);
  c.height_datum = o.string("height_datum");
  if (c.height_datum != "ellipsoid" && c.height_datum != "geoid")
    o.fail("height_datum", "'" + c.height_datum + "': the DEM's heights are above the \"ellipsoid\" or the \"geoid\"");
  c.geoid_undulation_m = o.number_or("geoid_undulation_m", 0.0, -150.0, 150.0);
  if (c.height_datum == "ellipsoid" && c.geoid_undulation_m != 0.0)
    o.fail("geoid_undulation_m", "only with height_datum \"geoid\"");
  RtmSettings& s = c.settings;
  s.fine_arcsec = o.number_or("fine_arcsec", s.fine_arcsec, 0.5, 600.0);
  s.reference_arcmin = o.number_or("reference_arcmin", s.reference_arcmin, 1.0, 600.0);
  s.density_kg_m3 = o.number_or("density_kg_m3", s.density_kg_m3, 100.0, 10000.0);
  s.radius_km = o.number_or("radius_km", s.radius_km, 1.0, 500.0);
  if (o.has("cache")) {
    const std::filesystem::path cp(o.string("cache"));
    c.cache = (cp.is_relative() && !base_dir.empty()) ? (std::filesystem::path(base_dir) / cp).string() : cp.string();
  }
  o.finish();
  return c;
}

nlohmann::json to_json(const RtmConfig& c) {
  nlohmann::json j = {{"dem", c.dem},
          {"height_datum", c.height_datum},
          {"geoid_undulation_m", c.geoid_undulation_m},
          {"fine_arcsec", c.settings.fine_arcsec},
          {"reference_arcmin", c.settings.reference_arcmin},
          {"density_kg_m3", c.settings.density_kg_m3},
          {"radius_km", c.settings.radius_km}};
  if (!c.cache.empty()) j["cache"] = c.cache;
  return j;
}

RtmReduction::RtmReduction(const RtmConfig& c, const std::vector<GnssFix>& gnss) : c_(c) {
  if (gnss.empty()) throw InputError("rtm", "no GNSS positions to reduce along");
  GeoBox box{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
             std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (const GnssFix& f : gnss) {
    box.south_deg = std::min(box.south_deg, f.lat_rad / kDeg_rad);
    box.north_deg = std::max(box.north_deg, f.lat_rad / kDeg_rad);
    box.west_deg = std::min(box.west_deg, f.lon_rad / kDeg_rad);
    box.east_deg = std::max(box.east_deg, f.lon_rad / kDeg_rad);
  }
  DemGrid dem = read_dem_file(c.dem);
  require_covers(dem, rtm_needed_box(box, c.settings.radius_km));
  for (double& h : dem.height_m) h += c.geoid_undulation_m;  // to ellipsoidal heights, as the GNSS's
  model_ = std::make_unique<RtmModel>(dem, c.settings);
  cache_ = std::make_unique<RtmLatticeCache>(*model_, default_lattice_spacing(*model_));
  if (!c.cache.empty()) {
    std::ifstream in(c.cache, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    if (in && cache_->deserialize(bytes.str())) loaded_nodes_ = cache_->nodes();
  }
}

void RtmReduction::save_cache() const {
  if (c_.cache.empty() || cache_->nodes() == loaded_nodes_) return;
  write_file_atomically(c_.cache, cache_->serialize());
}

Eigen::Vector3d RtmReduction::disturbance_ned(double lat_rad, double lon_rad, double h_m) const {
  return cache_->effect_mgal(lat_rad / kDeg_rad, lon_rad / kDeg_rad, h_m) * kMgal_mps2;
}

nlohmann::json RtmReduction::report() const {
  nlohmann::json j = to_json(c_);
  j["applied"] = true;
  j["dem_rows"] = model_->fine().rows;
  j["dem_cols"] = model_->fine().cols;
  j["lattice_nodes"] = cache_->nodes();
  j["lattice_nodes_from_cache"] = loaded_nodes_;
  j["method"] = "remove-restore: RTM effect added to normal gravity in the mechanization, restored before the low-pass";
  return j;
}

}  // namespace strapgrav
