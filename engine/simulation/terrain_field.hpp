/**
 * @file terrain_field.hpp
 * @brief A synthetic rough terrain for the simulator (issue 17): its DEM and
 *        the attraction of its residual masses (the RTM effect, by the same
 *        prism sum as the processing's reduction, engine/terrain), added to
 *        the point-mass field as the simulation's truth.
 *
 * Why the residual and not the whole terrain: the point-mass field already
 * stands for the long wavelengths of the real field; the terrain adds what a
 * 15″ DEM carries above its 30′ mean, the part the RTM reduction removes.
 *
 * JSON (scenario "gravity_field"."terrain"; all keys optional, unknown keys
 * are errors):
 * | key | unit | default | meaning |
 * |---|---|---|---|
 * | enabled | bool | false | add the terrain |
 * | peaks | integer | 60 | number of Gaussian peaks (0: flat terrain) |
 * | peak_min_m, peak_max_m | m | 2000, 3000 | range of the peaks' heights above the base |
 * | width_min_km, width_max_km | km | 2, 6 | range of their σ half-widths |
 * | base_m | m | 500 | height of the plain |
 * | seed | integer | 1 | draw of the peaks |
 * | spacing_arcsec | ″ | 15 | DEM spacing |
 * | radius_km | km | 50 | integration radius of the truth (the DEM spans the field's square plus this on each side) |
 * | reference_arcmin | ′ | 30 | the reference surface of the residual |
 * | density_kg_m3 | kg/m³ | 2670 | density |
 *
 * `strapgrav simulate` writes the terrain's DEM as terrain_dem.asc (ESRI ASCII
 * grid, ellipsoidal heights) beside the recordings.
 */
#pragma once

#include <memory>
#include <nlohmann/json.hpp>

#include "engine/earth/gravity_model.hpp"
#include "engine/formats/json_reader.hpp"
#include "engine/terrain/rtm_model.hpp"

namespace strapgrav {

/// Parameters of the synthetic terrain (see the key table).
struct SyntheticTerrainSpec {
  bool enabled = false;          ///< add the terrain's effect
  int peaks = 60;                ///< Gaussian peaks
  double peak_min_m = 2000.0;    ///< lowest peak above the base, m
  double peak_max_m = 3000.0;    ///< highest peak above the base, m
  double width_min_km = 2.0;     ///< narrowest σ, km
  double width_max_km = 6.0;     ///< widest σ, km
  double base_m = 500.0;         ///< plain height, m
  unsigned seed = 1;             ///< draw of the peaks
  double spacing_arcsec = 15.0;  ///< DEM spacing, ″
  double radius_km = 50.0;       ///< integration radius of the truth, km
  double reference_arcmin = 30.0;  ///< reference surface width, ′
  double density_kg_m3 = 2670.0;   ///< density, kg/m³
};

/// Reads a SyntheticTerrainSpec strictly; calls o.finish(). @throws InputError naming the field
[[nodiscard]] SyntheticTerrainSpec synthetic_terrain_spec_from_json(JsonObject& o);

/// The spec as JSON (round-trips).
[[nodiscard]] nlohmann::json to_json(const SyntheticTerrainSpec& s);

/**
 * @brief The DEM of the terrain: a square of side extent_km + 2·radius_km
 *        centred on (lat0, lon0), heights base + Σ peaks (positions, heights
 *        and widths drawn from the seed, std::mt19937_64 with an explicit
 *        uniform mapping so that every platform draws the same terrain).
 */
[[nodiscard]] DemGrid synthetic_terrain_dem(const SyntheticTerrainSpec& s, double lat0_deg, double lon0_deg,
                                            double extent_km);

/// The RTM effect of a DEM as a disturbance field (thread-safe const calls).
class TerrainField final : public DisturbanceField {
 public:
  /// The field of `dem` under `settings`.
  TerrainField(const DemGrid& dem, const RtmSettings& settings) : model_(dem, settings) {}
  /// δg of the residual masses, NED, m/s².
  [[nodiscard]] Eigen::Vector3d disturbance_ned(double lat_rad, double lon_rad, double h_m) const override;
  /// The model (its fine DEM and reference surface).
  [[nodiscard]] const RtmModel& model() const { return model_; }

 private:
  RtmModel model_;
};

/// The sum of two disturbance fields (the second may be null). Borrows both.
class SumField final : public DisturbanceField {
 public:
  /// a + b (b may be nullptr).
  SumField(const DisturbanceField& a, const DisturbanceField* b) : a_(a), b_(b) {}
  /// a(p) + b(p), NED, m/s².
  [[nodiscard]] Eigen::Vector3d disturbance_ned(double lat_rad, double lon_rad, double h_m) const override {
    Eigen::Vector3d g = a_.disturbance_ned(lat_rad, lon_rad, h_m);
    if (b_ != nullptr) g += b_->disturbance_ned(lat_rad, lon_rad, h_m);
    return g;
  }

 private:
  const DisturbanceField& a_;
  const DisturbanceField* b_;
};

}  // namespace strapgrav
