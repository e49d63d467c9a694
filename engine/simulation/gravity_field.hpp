/**
 * @file gravity_field.hpp
 * @brief A physically consistent synthetic gravity disturbance field for the
 *        flight simulator: the gradient of the harmonic disturbing potential
 *        of buried point masses.
 *
 * The disturbing potential is T(r) = Σ_i GM_i / |r − r_i| (r, r_i in ECEF),
 * harmonic outside the sources (∇²T = 0), and the gravity disturbance is its
 * gradient δg = ∇T (Hofmann-Wellenhof & Moritz, "Physical Geodesy", 2nd ed.
 * 2006, §2.12: δg = grad T), resolved in the local NED frame. A positive mass
 * below the point gives δg_down > 0 (gravity stronger than normal), as
 * DESIGN.md requires. Being a true potential field, the disturbance is
 * curl-free, its components are mutually consistent (deflections of the
 * vertical match the down component) and it attenuates upward exactly as a
 * real field does (upward continuation): the shallow layers carry the short
 * wavelengths, which fade with height faster than the regional ones.
 *
 * Sources are drawn deterministically from a seed (std::mt19937_64 and an
 * explicit uniform mapping, so that every platform draws the same field) in
 * layers of given depth below the ellipsoid. Their masses are then scaled so
 * that each layer contributes its share (weight) of the RMS and the RMS of
 * δg_down on a grid at the reference height over the central square equals
 * rms_mgal.
 */
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <vector>

#include "engine/earth/gravity_model.hpp"
#include "engine/formats/json_reader.hpp"
#include "engine/simulation/terrain_field.hpp"

namespace strapgrav {

/// One layer of point-mass sources at a common nominal depth.
struct GravityFieldLayer {
  double depth_m;  ///< nominal depth below the ellipsoid, m (each source ±20 %)
  int count;       ///< number of sources of this layer
  double weight;   ///< relative RMS share: the layer alone has RMS ∝ weight
                   ///< (shares add in quadrature, as uncorrelated layers do)
};

/// The default layers: ~1000 sources from 1.5 km (half-wavelengths of
/// ~5 km at a flight level of 3000 m) to 30 km depth (regional trend).
[[nodiscard]] std::vector<GravityFieldLayer> default_gravity_field_layers();

/**
 * @brief Parameters of the synthetic field (scenario JSON "gravity_field").
 *
 * JSON keys (all optional; unknown keys are errors):
 * | key | unit | meaning |
 * |---|---|---|
 * | enabled | bool | false: zero disturbance everywhere |
 * | origin_lat_deg, origin_lon_deg | deg | centre of the survey square |
 * | extent_km | km | side of the square (sources extend beyond it) |
 * | rms_mgal | mGal | RMS of δg_down at reference_height_m over the square |
 * | reference_height_m | m | ellipsoidal height of the RMS grid |
 * | seed | integer 0..2³²−1 | random draw of the sources |
 * | layers | [{depth_m, count, weight}] | replaces the default layers |
 * | terrain | object | a synthetic rough terrain added to the field (terrain_field.hpp; off by default) |
 */
struct GravityFieldSpec {
  bool enabled = true;                 ///< false → zero field
  double origin_lat_deg = 50.0;        ///< centre latitude, deg
  double origin_lon_deg = 10.0;        ///< centre longitude, deg
  double extent_km = 200.0;            ///< side of the central square, km
  double rms_mgal = 30.0;              ///< target RMS of δg_down, mGal
  double reference_height_m = 3000.0;  ///< height of the RMS grid, m
  unsigned seed = 1;                   ///< seed of the source positions and signs
  std::vector<GravityFieldLayer> layers = default_gravity_field_layers();  ///< source layers
  SyntheticTerrainSpec terrain;        ///< the synthetic terrain (disabled by default)
};

/// Reads a GravityFieldSpec strictly (see the key table); calls o.finish().
/// @throws InputError naming the field path
[[nodiscard]] GravityFieldSpec gravity_field_spec_from_json(JsonObject& o);

/// The spec as JSON (round-trips through gravity_field_spec_from_json).
[[nodiscard]] nlohmann::json to_json(const GravityFieldSpec& s);

/// One point mass: position and GM = G·m (may be negative: a mass deficit).
struct PointMass {
  Eigen::Vector3d r_ecef_m;  ///< position, ECEF, m
  double gm_m3ps2;           ///< G·m, m³/s²
};

/**
 * @brief The disturbance field of a set of point masses, δg = ∇T.
 *
 * Sources are kept as a struct of arrays for a fast inner loop (~1000
 * sources, a few µs per call). Thread-safe for concurrent const calls.
 */
class PointMassField final : public DisturbanceField {
 public:
  /**
   * @brief Draws and scales the sources of the spec (a disabled spec, or
   *        rms_mgal = 0, gives an empty, zero field).
   * @throws InputError if the spec is inconsistent (e.g. no sources)
   */
  explicit PointMassField(const GravityFieldSpec& s);

  /// A field of explicitly given sources (tests, custom anomalies).
  explicit PointMassField(const std::vector<PointMass>& sources);

  /// δg = ∇T in NED at the geodetic point, m/s² (down > 0: stronger gravity).
  [[nodiscard]] Eigen::Vector3d disturbance_ned(double lat_rad, double lon_rad,
                                                double h_m) const override;

  /// Disturbing potential T at the geodetic point, m²/s².
  [[nodiscard]] double potential(double lat_rad, double lon_rad, double h_m) const;

  /// ∇T in ECEF at an ECEF point, m/s².
  [[nodiscard]] Eigen::Vector3d gradient_ecef(const Eigen::Vector3d& r_ecef_m) const;

  /// T at an ECEF point, m²/s².
  [[nodiscard]] double potential_ecef(const Eigen::Vector3d& r_ecef_m) const;

  /// Number of sources.
  [[nodiscard]] std::size_t size() const { return gm_.size(); }

  /// Source i (0 ≤ i < size()).
  [[nodiscard]] PointMass source(std::size_t i) const;

 private:
  void add(const Eigen::Vector3d& r_ecef_m, double gm_m3ps2);
  std::vector<double> x_m_, y_m_, z_m_, gm_;  // struct of arrays, ECEF
};

}  // namespace strapgrav
