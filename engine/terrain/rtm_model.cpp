// The multi-resolution RTM sum: the pyramid of aggregated residual masses
// and its traversal (prisms near the point, point masses with dipole far).
#include "engine/terrain/rtm_model.hpp"

#include <algorithm>
#include <cmath>

#include "engine/core/error.hpp"
#include "engine/core/units.hpp"
#include "engine/earth/earth.hpp"
#include "engine/terrain/prism.hpp"

namespace strapgrav {

namespace {
constexpr int kBranch = 4;  ///< children per side of a block
constexpr int kLevels = 3;  ///< aggregated levels above the fine cells
}  // namespace

/// The evaluation point and its local frame constants.
struct RtmModel::Point {
  double lat_deg, lon_deg, h_m;
  double m_m, n_cos_m;   ///< metres per radian of latitude (M) and of longitude (N cos φ)
  double sin_lat;        ///< sin φ, for the first-order change of cos φ with latitude
  double n_m;            ///< prime-vertical radius N
  double two_r_m;        ///< 2√(MN), for the curvature drop
  double radius_m;       ///< integration radius
  std::vector<double> half_diag_m;  ///< per level: half the horizontal diagonal of a cell
};

RtmModel::RtmModel(const DemGrid& dem, const RtmSettings& s) : s_(s) {
  if (dem.rows < 2 || dem.cols < 2) throw InputError(dem.source, "the DEM has fewer than 2 × 2 cells");
  if (!(s.density_kg_m3 > 0.0) || !(s.radius_km > 0.0) || !(s.fine_arcsec > 0.0) || !(s.reference_arcmin > 0.0))
    throw InputError("rtm", "density, radius and resolutions must be positive");
  fine_ = block_mean(dem, s.fine_arcsec / 3600.0);
  reference_ = moving_average(fine_, s.reference_arcmin / 60.0);
  build_pyramid();
}

void RtmModel::build_pyramid() {
  const DemGrid& f = fine_;
  Level l0;
  l0.rows = f.rows;
  l0.cols = f.cols;
  const std::size_t n0 = static_cast<std::size_t>(f.rows) * f.cols;
  l0.mass_kg.resize(n0);
  l0.h_m.resize(n0);
  l0.m_lat_kgrad.assign(n0, 0.0);
  l0.m_lon_kgrad.assign(n0, 0.0);
  l0.m_h_kgm.assign(n0, 0.0);
  for (int r = 0; r < f.rows; ++r) {
    const double lat = f.lat_centre_deg(r) * kDeg_rad;
    const earth::Radii rad = earth::radii(lat);
    const double area_m2 = f.dlat_deg * kDeg_rad * rad.meridian_m * f.dlon_deg * kDeg_rad * rad.prime_vertical_m * std::cos(lat);
    for (int c = 0; c < f.cols; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * f.cols + c;
      l0.mass_kg[i] = s_.density_kg_m3 * area_m2 * (f.height_m[i] - reference_.height_m[i]);
      l0.h_m[i] = 0.5 * (f.height_m[i] + reference_.height_m[i]);
    }
  }
  levels_.push_back(std::move(l0));
  for (int lv = 1; lv <= kLevels; ++lv) {
    const Level& ch = levels_.back();
    Level up;
    up.size = ch.size * kBranch;
    up.rows = (ch.rows + kBranch - 1) / kBranch;
    up.cols = (ch.cols + kBranch - 1) / kBranch;
    const std::size_t n = static_cast<std::size_t>(up.rows) * up.cols;
    up.mass_kg.assign(n, 0.0);
    up.h_m.assign(n, 0.0);
    up.m_lat_kgrad.assign(n, 0.0);
    up.m_lon_kgrad.assign(n, 0.0);
    up.m_h_kgm.assign(n, 0.0);
    const double dlat = f.dlat_deg * kDeg_rad, dlon = f.dlon_deg * kDeg_rad;
    for (int r = 0; r < up.rows; ++r)
      for (int c = 0; c < up.cols; ++c) {
        const std::size_t i = static_cast<std::size_t>(r) * up.cols + c;
        int count = 0;
        for (int a = 0; a < kBranch; ++a)
          for (int b = 0; b < kBranch; ++b) {
            const int cr = r * kBranch + a, cc = c * kBranch + b;
            if (cr >= ch.rows || cc >= ch.cols) continue;
            up.h_m[i] += ch.h_m[static_cast<std::size_t>(cr) * ch.cols + cc];
            ++count;
          }
        up.h_m[i] /= count;
        for (int a = 0; a < kBranch; ++a)
          for (int b = 0; b < kBranch; ++b) {
            const int cr = r * kBranch + a, cc = c * kBranch + b;
            if (cr >= ch.rows || cc >= ch.cols) continue;
            const std::size_t j = static_cast<std::size_t>(cr) * ch.cols + cc;
            // Offsets of the child's centre from the block's, in fine cells.
            const double off_r = (a + 0.5) * ch.size - 0.5 * up.size, off_c = (b + 0.5) * ch.size - 0.5 * up.size;
            const double m = ch.mass_kg[j];
            up.mass_kg[i] += m;
            up.m_lat_kgrad[i] += ch.m_lat_kgrad[j] + m * off_r * dlat;
            up.m_lon_kgrad[i] += ch.m_lon_kgrad[j] + m * off_c * dlon;
            up.m_h_kgm[i] += ch.m_h_kgm[j] + m * (ch.h_m[j] - up.h_m[i]);
          }
      }
    levels_.push_back(std::move(up));
  }
}

void RtmModel::add_fine_cell(const Point& p, int r, int c, double d3_m, Eigen::Vector3d& g) const {
  const std::size_t i = static_cast<std::size_t>(r) * fine_.cols + c;
  const double hf = fine_.height_m[i], hr = reference_.height_m[i];
  if (hf == hr) return;
  const double dlat = (fine_.lat_centre_deg(r) - p.lat_deg) * kDeg_rad;
  const double x = dlat * p.m_m;
  const double n_cos = p.n_cos_m - 0.5 * dlat * p.sin_lat * p.n_m;  // N cos φ̄, φ̄ the mean latitude
  const double y = (fine_.lon_centre_deg(c) - p.lon_deg) * kDeg_rad * n_cos;
  const double drop = (x * x + y * y) / p.two_r_m;
  if (d3_m > s_.prism_factor * 2.0 * p.half_diag_m[0]) {
    g += point_mass_attraction_mps2({x, y, p.h_m - levels_[0].h_m[i] + drop}, levels_[0].mass_kg[i]);
    return;
  }
  const double hx = 0.5 * fine_.dlat_deg * kDeg_rad * p.m_m, hy = 0.5 * fine_.dlon_deg * kDeg_rad * n_cos;
  const PrismBounds b{x - hx, x + hx, y - hy, y + hy, p.h_m - std::max(hf, hr) + drop, p.h_m - std::min(hf, hr) + drop};
  g += prism_attraction_mps2(b, hf > hr ? s_.density_kg_m3 : -s_.density_kg_m3);
}

void RtmModel::visit(const Point& p, int level, int r, int c, Eigen::Vector3d& g) const {
  const Level& L = levels_[level];
  const std::size_t i = static_cast<std::size_t>(r) * L.cols + c;
  const double dlat = (fine_.south_deg + (r + 0.5) * L.size * fine_.dlat_deg - p.lat_deg) * kDeg_rad;
  const double x = dlat * p.m_m;
  const double n_cos = p.n_cos_m - 0.5 * dlat * p.sin_lat * p.n_m;
  const double y = (fine_.west_deg + (c + 0.5) * L.size * fine_.dlon_deg - p.lon_deg) * kDeg_rad * n_cos;
  const double dh2 = x * x + y * y, dh = std::sqrt(dh2);
  const double hd = p.half_diag_m[level];
  if (level == 0) {
    const double z = p.h_m - L.h_m[i] + dh2 / p.two_r_m;
    add_fine_cell(p, r, c, std::sqrt(dh2 + z * z), g);
    return;
  }
  if (dh - hd > p.radius_m) return;
  bool straddles = dh + hd > p.radius_m;
  if (level == 1 && straddles) {  // the radius is resolved at level 1
    if (dh > p.radius_m) return;
    straddles = false;
  }
  if (!straddles) {
    const double z = p.h_m - L.h_m[i] + dh2 / p.two_r_m;
    if (std::sqrt(dh2 + z * z) > s_.pm_factor * 2.0 * hd) {
      if (L.mass_kg[i] == 0.0 && L.m_h_kgm[i] == 0.0) return;
      const Eigen::Vector3d dipole(L.m_lat_kgrad[i] * p.m_m, L.m_lon_kgrad[i] * n_cos, -L.m_h_kgm[i]);
      g += point_mass_attraction_mps2({x, y, z}, L.mass_kg[i], dipole);
      return;
    }
  }
  const Level& C = levels_[level - 1];
  for (int a = 0; a < kBranch; ++a)
    for (int b = 0; b < kBranch; ++b) {
      const int cr = r * kBranch + a, cc = c * kBranch + b;
      if (cr < C.rows && cc < C.cols) visit(p, level - 1, cr, cc, g);
    }
}

namespace {

/// Index range [lo, hi) of the cells of size `cell_deg` starting at `origin_deg` that meet [a, b].
std::pair<int, int> cell_range(double origin_deg, double cell_deg, int count, double a, double b) {
  const int lo = std::max(0, static_cast<int>(std::floor((a - origin_deg) / cell_deg)));
  const int hi = std::min(count, static_cast<int>(std::floor((b - origin_deg) / cell_deg)) + 1);
  return {lo, hi};
}

}  // namespace

Eigen::Vector3d RtmModel::effect_mgal(double lat_deg, double lon_deg, double h_m) const {
  const double lat = lat_deg * kDeg_rad;
  const earth::Radii rad = earth::radii(lat);
  Point p{lat_deg, lon_deg, h_m, rad.meridian_m, rad.prime_vertical_m * std::cos(lat), std::sin(lat),
          rad.prime_vertical_m, 2.0 * std::sqrt(rad.meridian_m * rad.prime_vertical_m), s_.radius_km * 1e3, {}};
  for (const Level& L : levels_) {
    const double a = L.size * fine_.dlat_deg * kDeg_rad * p.m_m, b = L.size * fine_.dlon_deg * kDeg_rad * p.n_cos_m;
    p.half_diag_m.push_back(0.5 * std::sqrt(a * a + b * b));
  }
  const Level& top = levels_.back();
  const double dlat_deg = p.radius_m / p.m_m / kDeg_rad, dlon_deg = p.radius_m / p.n_cos_m / kDeg_rad;
  const auto [r0, r1] = cell_range(fine_.south_deg, top.size * fine_.dlat_deg, top.rows, lat_deg - dlat_deg, lat_deg + dlat_deg);
  const auto [c0, c1] = cell_range(fine_.west_deg, top.size * fine_.dlon_deg, top.cols, lon_deg - dlon_deg, lon_deg + dlon_deg);
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  for (int r = r0; r < r1; ++r)
    for (int c = c0; c < c1; ++c) visit(p, kLevels, r, c, g);
  return g / kMgal_mps2;
}

Eigen::Vector3d RtmModel::effect_all_prisms_mgal(double lat_deg, double lon_deg, double h_m) const {
  RtmModel all = *this;
  all.s_.prism_factor = 1e300;  // every fine cell a prism
  all.s_.pm_factor = 1e300;     // no block a point mass
  return all.effect_mgal(lat_deg, lon_deg, h_m);
}

GeoBox rtm_needed_box(const GeoBox& pts, double radius_km) {
  const double lat_max = std::max(std::abs(pts.south_deg), std::abs(pts.north_deg)) * kDeg_rad;
  const earth::Radii rad = earth::radii(lat_max);
  const double r_m = radius_km * 1e3;
  const double dlat = r_m / rad.meridian_m / kDeg_rad, dlon = r_m / (rad.prime_vertical_m * std::cos(lat_max)) / kDeg_rad;
  return {pts.south_deg - dlat, pts.north_deg + dlat, pts.west_deg - dlon, pts.east_deg + dlon};
}

}  // namespace strapgrav
