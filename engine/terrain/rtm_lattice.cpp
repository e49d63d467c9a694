// The lazily filled, trilinearly interpolated lattice of RTM effects.
#include "engine/terrain/rtm_lattice.hpp"

#include <cmath>

namespace strapgrav {

RtmLatticeSpacing default_lattice_spacing(const RtmModel& model) {
  return {model.fine().dlat_deg, model.fine().dlon_deg, 100.0};
}

RtmLatticeCache::RtmLatticeCache(const RtmModel& model, RtmLatticeSpacing spacing) : model_(model), spacing_(spacing) {}

const Eigen::Vector3d& RtmLatticeCache::node(std::int64_t i, std::int64_t j, std::int64_t k) {
  // 21 bits per index (offset to be non-negative): ±10⁶ nodes per axis.
  constexpr std::int64_t kOff = 1 << 20;
  const std::uint64_t key = (static_cast<std::uint64_t>(i + kOff) << 42) | (static_cast<std::uint64_t>(j + kOff) << 21) |
                            static_cast<std::uint64_t>(k + kOff);
  auto it = nodes_.find(key);
  if (it != nodes_.end()) return it->second;
  const Eigen::Vector3d v = model_.effect_mgal(static_cast<double>(i) * spacing_.dlat_deg,
                                               static_cast<double>(j) * spacing_.dlon_deg,
                                               static_cast<double>(k) * spacing_.dh_m);
  return nodes_.emplace(key, v).first->second;
}

Eigen::Vector3d RtmLatticeCache::effect_mgal(double lat_deg, double lon_deg, double h_m) {
  const double fi = lat_deg / spacing_.dlat_deg, fj = lon_deg / spacing_.dlon_deg, fk = h_m / spacing_.dh_m;
  const auto i = static_cast<std::int64_t>(std::floor(fi)), j = static_cast<std::int64_t>(std::floor(fj)),
             k = static_cast<std::int64_t>(std::floor(fk));
  const double u = fi - static_cast<double>(i), v = fj - static_cast<double>(j), w = fk - static_cast<double>(k);
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int c = 0; c < 2; ++c) {
        const double wt = (a ? u : 1.0 - u) * (b ? v : 1.0 - v) * (c ? w : 1.0 - w);
        if (wt != 0.0) g += wt * node(i + a, j + b, k + c);
      }
  return g;
}

}  // namespace strapgrav
