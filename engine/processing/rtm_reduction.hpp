/**
 * @file rtm_reduction.hpp
 * @brief The RTM reduction of a flight (issue 17): the configuration (config
 *        key "rtm"), and the known disturbance the filter is reduced by.
 *
 * Remove–restore (Forsberg 1984): the RTM effect δg_rtm of the DEM's
 * residual masses is added to normal gravity in the mechanization, so the
 * measurements are reduced by it and the filter's δg (and its third-order
 * Gauss–Markov process) models the smoother remainder; the gravity
 * references of the parked periods are reduced by δg_rtm at the parking
 * position; the smoothed δg is restored (δg = remainder + δg_rtm) before the
 * product's low-pass, so gravity.csv carries the whole field as without the
 * reduction; rtm.csv beside it holds the effect restored at each product row
 * (dgn/dge/dgd_rtm_mgal; gravity.csv − rtm.csv is the reduced product). The
 * effect is evaluated on a 3-D lattice (the fine DEM's
 * spacing, 100 m in height, rtm_lattice.hpp) along the flown track and
 * interpolated to every IMU epoch.
 *
 * The horizontal components on a short flight: a known field moves the
 * filter's split of the tilt and the horizontal δg (one observable
 * combination on a straight line) linearly, through δg's prior mean and,
 * for its down part, through the tilt's coupling with the vertical channel
 * in accelerations and climbs: a constant (30, −20, 40) mGal moves the N/E
 * product by +7.1/−4.8 mGal on 2 lines of 20 km. Over terrain this is exact
 * remove–restore: the reduced product is that of the flight without the
 * terrain (test_rtm_remove_restore, 0.1 mGal), and what it changes against
 * the plain processing is the terrain's own leakage into the split (README
 * "RTM"), not an error of the reduction.
 *
 * Keys (object "rtm"; absent: no reduction):
 * | key | unit | default | meaning |
 * |---|---|---|---|
 * | dem | path | — | the DEM (GeoTIFF or ESRI ASCII grid, geographic); relative to the config file |
 * | height_datum | "ellipsoid" or "geoid" | — (required) | what the DEM's heights are above |
 * | geoid_undulation_m | m | 0 | with "geoid": N over the area, added to the DEM's heights |
 * | fine_arcsec | ″ | 15 | resolution of the residual heights |
 * | reference_arcmin | ′ | 30 | reference surface (moving average) width |
 * | density_kg_m3 | kg/m³ | 2670 | density |
 * | radius_km | km | 100 | integration radius |
 * | cache | path | — (none) | lattice cache file, relative to the config file: read when it is of this DEM and these settings (rtm_cache_key), written back with the nodes this flight added, so the flights of a campaign over one DEM tile share it |
 */
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/core/types.hpp"
#include "engine/earth/gravity_model.hpp"
#include "engine/formats/json_reader.hpp"
#include "engine/terrain/rtm_lattice.hpp"

namespace strapgrav {

/// The "rtm" object of the processing config.
struct RtmConfig {
  std::string dem;                     ///< DEM path (empty: no reduction)
  std::string height_datum;            ///< "ellipsoid" or "geoid"
  double geoid_undulation_m = 0.0;     ///< N added to geoid heights, m
  RtmSettings settings;                ///< resolutions, density, radius
  std::string cache;                   ///< lattice cache file (empty: none)
};

/// Reads the "rtm" object; a relative dem is taken from base_dir. @throws InputError naming the field
[[nodiscard]] RtmConfig rtm_config_from_json(JsonObject& o, const std::string& base_dir);

/// The config as JSON (round-trips; report.json's "config.rtm").
[[nodiscard]] nlohmann::json to_json(const RtmConfig& c);

/// The RTM effect along one flight as the filter's known disturbance.
class RtmReduction final : public DisturbanceField {
 public:
  /**
   * @brief Reads the DEM, checks that it covers the GNSS track and the
   *        radius, builds the model.
   * @throws InputError naming the DEM and the uncovered box
   */
  RtmReduction(const RtmConfig& c, const std::vector<GnssFix>& gnss);
  /// δg_rtm, NED, m/s² (lattice-interpolated; not thread-safe).
  [[nodiscard]] Eigen::Vector3d disturbance_ned(double lat_rad, double lon_rad, double h_m) const override;
  /// What report.json records: the DEM, its grid, the settings, the nodes loaded and computed.
  [[nodiscard]] nlohmann::json report() const;
  /// Writes the lattice to the cache file (atomically) when one is configured and nodes were added.
  void save_cache() const;

 private:
  RtmConfig c_;
  std::unique_ptr<RtmModel> model_;
  std::unique_ptr<RtmLatticeCache> cache_;  // mutable state behind a const interface: one flight, one thread
  std::size_t loaded_nodes_ = 0;            // nodes read from the cache file
};

}  // namespace strapgrav
