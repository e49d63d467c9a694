#include "engine/simulation/gravity_field.hpp"
#include "engine/core/units.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "engine/earth/earth.hpp"

namespace strapgrav {

namespace {

/// Nominal depth of each source is scaled by a factor uniform in
/// [1 − kDepthJitter, 1 + kDepthJitter], so that a layer is not a single
/// wavelength.
constexpr double kDepthJitter = 0.2;
/// Magnitudes are uniform in [1 − kMassJitter, 1 + kMassJitter] (random sign).
constexpr double kMassJitter = 0.5;
/// Sources extend beyond the central square by kMarginShare·extent +
/// kMarginDepths·depth on every side, so that its edges are not empty (a
/// point mass at depth d is felt within a few d).
constexpr double kMarginShare = 0.1;
constexpr double kMarginDepths = 2.0;
/// The RMS grid samples the shortest wavelength present: its spacing is at
/// most half the smallest source distance (min depth + reference height) ...
constexpr double kGridSpacingPerDistance = 0.5;
/// ... with between these many points per side.
constexpr int kGridMinPerSide = 21;
constexpr int kGridMaxPerSide = 201;

/// Uniform double in [0, 1) from the 53 high bits of a std::mt19937_64 draw
/// (explicit, so every standard library draws the same field).
double uniform01(std::mt19937_64& eng) {
  return static_cast<double>(eng() >> 11) * 0x1.0p-53;
}

/// Geodetic point at north/east offsets (m) from the origin on a sphere of
/// the origin's radii of curvature (a map projection: only used to place
/// sources and grid points, not for any physics).
earth::Geodetic map_point(double lat0_rad, double lon0_rad, const earth::Radii& r, double north_m,
                          double east_m, double h_m) {
  return {lat0_rad + north_m / r.meridian_m,
          lon0_rad + east_m / (r.prime_vertical_m * std::cos(lat0_rad)), h_m};
}

}  // namespace

std::vector<GravityFieldLayer> default_gravity_field_layers() {
  // depth_m, count, weight: short-wavelength upper crust to regional trend.
  return {{1500.0, 400, 0.30}, {4000.0, 300, 0.40}, {10000.0, 200, 0.55}, {30000.0, 100, 0.70}};
}

GravityFieldSpec gravity_field_spec_from_json(JsonObject& o) {
  GravityFieldSpec s;
  s.enabled = o.boolean_or("enabled", s.enabled);
  s.origin_lat_deg = o.number_or("origin_lat_deg", s.origin_lat_deg, -89.0, 89.0);
  s.origin_lon_deg = o.number_or("origin_lon_deg", s.origin_lon_deg, -360.0, 360.0);
  s.extent_km = o.number_or("extent_km", s.extent_km, 1.0, 2000.0);
  s.rms_mgal = o.number_or("rms_mgal", s.rms_mgal, 0.0, 1000.0);
  s.reference_height_m = o.number_or("reference_height_m", s.reference_height_m, -500.0, 20000.0);
  s.seed = static_cast<unsigned>(o.integer_or("seed", s.seed, 0, 4294967295L));
  if (o.has("layers")) {
    s.layers.clear();
    for (auto& l : o.objects("layers")) {
      GravityFieldLayer layer{};
      layer.depth_m = l.number("depth_m", 10.0, 200000.0);
      layer.count = static_cast<int>(l.integer("count", 0, 100000));
      layer.weight = l.number("weight", 0.0);
      l.finish();
      s.layers.push_back(layer);
    }
    if (s.enabled && s.rms_mgal > 0.0) {
      long total = 0;
      double wsum = 0.0;
      for (const auto& l : s.layers) {
        if (l.weight > 0.0) total += l.count;
        wsum += l.weight;
      }
      if (total == 0 || wsum <= 0.0)
        o.fail("layers", "needs at least one layer with count > 0 and weight > 0");
    }
  }
  if (o.has("terrain")) {
    JsonObject t = o.object("terrain");
    s.terrain = synthetic_terrain_spec_from_json(t);
  }
  o.finish();
  return s;
}

nlohmann::json to_json(const GravityFieldSpec& s) {
  nlohmann::json layers = nlohmann::json::array();
  for (const auto& l : s.layers)
    layers.push_back({{"depth_m", l.depth_m}, {"count", l.count}, {"weight", l.weight}});
  nlohmann::json j = {{"enabled", s.enabled},
          {"origin_lat_deg", s.origin_lat_deg},
          {"origin_lon_deg", s.origin_lon_deg},
          {"extent_km", s.extent_km},
          {"rms_mgal", s.rms_mgal},
          {"reference_height_m", s.reference_height_m},
          {"seed", s.seed},
          {"layers", layers}};
  // Only an enabled terrain is recorded: scenario.json of a run without one stays as it was.
  if (s.terrain.enabled) j["terrain"] = to_json(s.terrain);
  return j;
}

void PointMassField::add(const Eigen::Vector3d& r, double gm) {
  x_m_.push_back(r.x());
  y_m_.push_back(r.y());
  z_m_.push_back(r.z());
  gm_.push_back(gm);
}

PointMassField::PointMassField(const std::vector<PointMass>& sources) {
  for (const auto& p : sources) add(p.r_ecef_m, p.gm_m3ps2);
}

PointMassField::PointMassField(const GravityFieldSpec& s) {
  if (!s.enabled || s.rms_mgal <= 0.0) return;
  if (!(s.extent_km > 0.0)) throw InputError("gravity_field.extent_km: must be > 0");

  const double lat0 = s.origin_lat_deg * kDeg_rad;
  const double lon0 = s.origin_lon_deg * kDeg_rad;
  const earth::Radii r0 = earth::radii(lat0);
  const double extent_m = s.extent_km * 1000.0;

  // 1. Unit-scaled sources, layer by layer (deterministic from the seed).
  std::mt19937_64 eng(s.seed);
  struct Unit {
    Eigen::Vector3d r;
    double gm;
  };
  std::vector<std::vector<Unit>> layers;
  std::vector<double> weights;
  double min_depth_m = std::numeric_limits<double>::infinity();
  for (std::size_t li = 0; li < s.layers.size(); ++li) {
    const auto& l = s.layers[li];
    if (!(l.depth_m > 0.0) || l.count < 0 || !(l.weight >= 0.0))
      throw InputError("gravity_field.layers[" + std::to_string(li) +
                       "]: needs depth_m > 0, count >= 0, weight >= 0");
    std::vector<Unit> units;
    const double half_m = 0.5 * extent_m + kMarginShare * extent_m + kMarginDepths * l.depth_m;
    for (int j = 0; j < l.count; ++j) {
      // Always draw five numbers per source, so layers stay independent of
      // each other's weights.
      const double north_m = (2.0 * uniform01(eng) - 1.0) * half_m;
      const double east_m = (2.0 * uniform01(eng) - 1.0) * half_m;
      const double depth_m = l.depth_m * (1.0 + kDepthJitter * (2.0 * uniform01(eng) - 1.0));
      const double sign = uniform01(eng) < 0.5 ? -1.0 : 1.0;
      const double mag = 1.0 + kMassJitter * (2.0 * uniform01(eng) - 1.0);
      const earth::Geodetic g = map_point(lat0, lon0, r0, north_m, east_m, -depth_m);
      units.push_back({earth::geodetic_to_ecef(g.lat_rad, g.lon_rad, g.h_m), sign * mag});
    }
    if (l.weight > 0.0 && l.count > 0) {
      layers.push_back(std::move(units));
      weights.push_back(l.weight);
      min_depth_m = std::min(min_depth_m, l.depth_m * (1.0 - kDepthJitter));
    }
  }
  if (layers.empty())
    throw InputError("gravity_field.layers: needs at least one layer with count > 0 and weight > 0");

  // 2. δg_down of each unit-scaled layer on the grid at the reference height.
  const double distance_m = min_depth_m + std::max(s.reference_height_m, 0.0);
  const int per_side = std::clamp(
      static_cast<int>(std::ceil(extent_m / (kGridSpacingPerDistance * distance_m))) + 1,
      kGridMinPerSide, kGridMaxPerSide);
  const std::size_t npts = static_cast<std::size_t>(per_side) * static_cast<std::size_t>(per_side);
  std::vector<std::vector<double>> down(layers.size(), std::vector<double>(npts, 0.0));
  for (int i = 0; i < per_side; ++i) {
    for (int k = 0; k < per_side; ++k) {
      const double north_m = extent_m * (static_cast<double>(i) / (per_side - 1) - 0.5);
      const double east_m = extent_m * (static_cast<double>(k) / (per_side - 1) - 0.5);
      const earth::Geodetic g = map_point(lat0, lon0, r0, north_m, east_m, s.reference_height_m);
      const Eigen::Vector3d r = earth::geodetic_to_ecef(g.lat_rad, g.lon_rad, g.h_m);
      const Eigen::Vector3d d_axis = earth::ecef_to_ned(g.lat_rad, g.lon_rad).row(2).transpose();
      const std::size_t p = static_cast<std::size_t>(i) * static_cast<std::size_t>(per_side) +
                            static_cast<std::size_t>(k);
      for (std::size_t li = 0; li < layers.size(); ++li) {
        Eigen::Vector3d grad = Eigen::Vector3d::Zero();
        for (const auto& u : layers[li]) {
          const Eigen::Vector3d dr = r - u.r;
          const double rho2 = dr.squaredNorm();
          grad -= dr * (u.gm / (rho2 * std::sqrt(rho2)));
        }
        down[li][p] = d_axis.dot(grad);
      }
    }
  }

  // 3. Scale: layer l alone gets RMS (w_l/‖w‖)·rms, then one common factor
  //    makes the RMS of the sum exact on the grid (the layers are only
  //    nearly uncorrelated).
  auto rms = [](const std::vector<double>& v) {
    double ss = 0.0;
    for (double x : v) ss += x * x;
    return std::sqrt(ss / static_cast<double>(v.size()));
  };
  const double target_mps2 = s.rms_mgal * kMgal_mps2;
  double wnorm = 0.0;
  for (double w : weights) wnorm += w * w;
  wnorm = std::sqrt(wnorm);
  std::vector<double> scale(layers.size(), 0.0);
  std::vector<double> total(npts, 0.0);
  for (std::size_t li = 0; li < layers.size(); ++li) {
    const double r_l = rms(down[li]);
    if (!(r_l > 0.0)) continue;
    scale[li] = weights[li] / wnorm * target_mps2 / r_l;
    for (std::size_t p = 0; p < npts; ++p) total[p] += scale[li] * down[li][p];
  }
  const double r_total = rms(total);
  if (!(r_total > 0.0)) throw InputError("gravity_field: the sources produce no field");
  const double common = target_mps2 / r_total;
  for (std::size_t li = 0; li < layers.size(); ++li)
    for (const auto& u : layers[li]) add(u.r, u.gm * scale[li] * common);
}

PointMass PointMassField::source(std::size_t i) const {
  return {Eigen::Vector3d(x_m_.at(i), y_m_.at(i), z_m_.at(i)), gm_.at(i)};
}

Eigen::Vector3d PointMassField::gradient_ecef(const Eigen::Vector3d& r) const {
  // ∇(GM/ρ) = −GM·(r − r_i)/ρ³.
  const double rx = r.x();
  const double ry = r.y();
  const double rz = r.z();
  double gx = 0.0;
  double gy = 0.0;
  double gz = 0.0;
  const std::size_t n = gm_.size();
  const double* xs = x_m_.data();
  const double* ys = y_m_.data();
  const double* zs = z_m_.data();
  const double* gms = gm_.data();
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = rx - xs[i];
    const double dy = ry - ys[i];
    const double dz = rz - zs[i];
    const double rho2 = dx * dx + dy * dy + dz * dz;
    const double f = gms[i] / (rho2 * std::sqrt(rho2));
    gx -= f * dx;
    gy -= f * dy;
    gz -= f * dz;
  }
  return {gx, gy, gz};
}

double PointMassField::potential_ecef(const Eigen::Vector3d& r) const {
  double t = 0.0;
  for (std::size_t i = 0; i < gm_.size(); ++i) {
    const double dx = r.x() - x_m_[i];
    const double dy = r.y() - y_m_[i];
    const double dz = r.z() - z_m_[i];
    t += gm_[i] / std::sqrt(dx * dx + dy * dy + dz * dz);
  }
  return t;
}

Eigen::Vector3d PointMassField::disturbance_ned(double lat_rad, double lon_rad, double h_m) const {
  if (gm_.empty()) return Eigen::Vector3d::Zero();
  // ECEF position and C_e^n from one set of sines and cosines
  // (Groves eq. 2.112 and 2.150).
  const double sl = std::sin(lat_rad);
  const double cl = std::cos(lat_rad);
  const double so = std::sin(lon_rad);
  const double co = std::cos(lon_rad);
  const double n_m = earth::radii(lat_rad).prime_vertical_m;
  const Eigen::Vector3d r((n_m + h_m) * cl * co, (n_m + h_m) * cl * so,
                          (n_m * (1.0 - earth::kE2) + h_m) * sl);
  const Eigen::Vector3d g = gradient_ecef(r);
  return {-sl * co * g.x() - sl * so * g.y() + cl * g.z(),  // north
          -so * g.x() + co * g.y(),                          // east
          -cl * co * g.x() - cl * so * g.y() - sl * g.z()};  // down
}

double PointMassField::potential(double lat_rad, double lon_rad, double h_m) const {
  if (gm_.empty()) return 0.0;
  return potential_ecef(earth::geodetic_to_ecef(lat_rad, lon_rad, h_m));
}

}  // namespace strapgrav
