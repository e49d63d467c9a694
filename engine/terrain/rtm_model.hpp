/**
 * @file rtm_model.hpp
 * @brief The residual terrain model (RTM) effect of a DEM: the attraction of
 *        the masses between the fine DEM and its smooth reference surface,
 *        by prisms near the point and aggregated point masses farther out.
 *
 * Forsberg (1984, OSU report 355; Forsberg & Tscherning 1981) reduce
 * airborne and ground gravity by the RTM effect: the residual heights
 * Δh = h_fine − h_ref (h_ref the DEM smoothed to the resolution of the long
 * wavelengths, here a 30′ moving average) carry the terrain's short
 * wavelengths; their attraction at density ρ is removed before filtering and
 * restored after. Each fine cell is a column from h_ref to h_fine (density +ρ
 * where the terrain is above the reference, −ρ below).
 *
 * Multi-resolution sum (Forsberg 1984, §5, the inner/outer zone scheme): the
 * fine cells are aggregated into a pyramid of 4 × 4 blocks (levels 1..3, 1′,
 * 4′, 16′ at a 15″ DEM), each holding its net mass and first mass moment.
 * A block farther than pm_factor × its diagonal (3-D distance to its centre)
 * is a point mass with its dipole; nearer, its 16 children are visited. A fine
 * cell farther than prism_factor × its diagonal is a point mass at the
 * middle of its column, nearer a closed-form prism (Nagy et al. 2000). The
 * integration radius is resolved at level 1 (blocks of 4 × 4 fine cells are
 * in when their centre is). The error of the scheme against the sum of all
 * fine prisms is tested (tests/unit/terrain/test_rtm_model.cpp).
 *
 * Geometry: local NED at the point, x = Δφ·M, y = Δλ·N·cos φ̄ (φ̄ the mean
 * latitude of the point and the cell), and the curvature drop (x²+y²)/(2R)
 * added to the depth of every mass (R = √(MN)); a flat-earth sum would put
 * the cells 100 km away 785 m too high.
 */
#pragma once

#include <Eigen/Core>
#include <vector>

#include "engine/terrain/dem_grid.hpp"

namespace strapgrav {

/// Parameters of the RTM reduction (config keys rtm.*).
struct RtmSettings {
  double density_kg_m3 = 2670.0;    ///< topographic density, kg/m³
  double radius_km = 100.0;         ///< integration radius, km
  double fine_arcsec = 15.0;        ///< resolution of the residual heights, ″ (a finer DEM is block-averaged)
  double reference_arcmin = 30.0;   ///< width of the reference surface's moving average, ′
  double prism_factor = 5.0;        ///< fine cells nearer than this × their diagonal are prisms
  double pm_factor = 4.0;           ///< blocks farther than this × their diagonal are point masses
};

/// The box a DEM must cover for points in `points`: the points' box widened
/// by the integration radius (at the box's largest |latitude|).
[[nodiscard]] GeoBox rtm_needed_box(const GeoBox& points, double radius_km);

/// The RTM effect of one DEM (immutable once built; safe to share between threads).
class RtmModel {
 public:
  /**
   * @brief Builds the residual heights and their pyramid.
   * @param dem heights above the declared datum, m (geographic grid)
   * @param s the settings
   */
  RtmModel(const DemGrid& dem, const RtmSettings& s);

  /// The RTM effect (attraction of the residual masses) at a point, NED, mGal.
  [[nodiscard]] Eigen::Vector3d effect_mgal(double lat_deg, double lon_deg, double h_m) const;

  /// The same as the sum of every fine cell within the radius as a prism:
  /// the reference the multi-resolution scheme is tested against (slow).
  [[nodiscard]] Eigen::Vector3d effect_all_prisms_mgal(double lat_deg, double lon_deg, double h_m) const;

  /// The box the DEM must cover for points in `points` (the points' box and the radius).
  [[nodiscard]] GeoBox needed_box(const GeoBox& points) const { return rtm_needed_box(points, s_.radius_km); }

  /// The fine DEM the residuals are made of.
  [[nodiscard]] const DemGrid& fine() const { return fine_; }
  /// The reference surface (moving average of fine()).
  [[nodiscard]] const DemGrid& reference() const { return reference_; }
  /// The settings.
  [[nodiscard]] const RtmSettings& settings() const { return s_; }

 private:
  /// One level of the pyramid (level 0: the fine cells).
  struct Level {
    int rows = 0, cols = 0, size = 1;  ///< cells, and fine cells per side of a cell
    std::vector<double> mass_kg;       ///< net mass
    std::vector<double> h_m;           ///< height of the reference point (level 0: mid-column)
    std::vector<double> m_lat_kgrad;   ///< first moment in latitude about the centre, kg·rad
    std::vector<double> m_lon_kgrad;   ///< first moment in longitude, kg·rad
    std::vector<double> m_h_kgm;       ///< first moment in height, kg·m
  };
  struct Point;

  void build_pyramid();
  void visit(const Point& p, int level, int r, int c, Eigen::Vector3d& g) const;
  void add_fine_cell(const Point& p, int r, int c, double d3_m, Eigen::Vector3d& g) const;

  RtmSettings s_;
  DemGrid fine_, reference_;
  std::vector<Level> levels_;
};

}  // namespace strapgrav
