/**
 * @file rtm_lattice.hpp
 * @brief A cache of the RTM effect of one DEM on a 3-D lattice (latitude,
 *        longitude, height), filled lazily where points fall and
 *        interpolated trilinearly: a second flight over the same area
 *        reuses the nodes the first one computed.
 *
 * The RTM effect at flight height varies on scales of the height above the
 * terrain, so a lattice of the fine DEM's spacing and ~100 m in height
 * interpolates it to a small fraction of its size (the error is tested
 * against the direct sum); near the ground use the model directly.
 * Not thread-safe: one cache per thread (or a lock around effect_mgal).
 */
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>

#include "engine/terrain/rtm_model.hpp"

namespace strapgrav {

/// Lattice spacing of an RtmLatticeCache.
struct RtmLatticeSpacing {
  double dlat_deg;  ///< north–south spacing, deg
  double dlon_deg;  ///< east–west spacing, deg
  double dh_m;      ///< vertical spacing, m
};

/// The default lattice of a model: its fine cell size and 100 m in height.
[[nodiscard]] RtmLatticeSpacing default_lattice_spacing(const RtmModel& model);

/// The lazily filled lattice of one RTM model (the model must outlive it).
class RtmLatticeCache {
 public:
  /// A cache of `model` on the lattice `spacing`.
  RtmLatticeCache(const RtmModel& model, RtmLatticeSpacing spacing);

  /// The RTM effect at a point, NED, mGal, interpolated from the lattice
  /// (the 8 surrounding nodes, computed on first use).
  [[nodiscard]] Eigen::Vector3d effect_mgal(double lat_deg, double lon_deg, double h_m);

  /// Nodes computed so far.
  [[nodiscard]] std::size_t nodes() const { return nodes_.size(); }

 private:
  const Eigen::Vector3d& node(std::int64_t i, std::int64_t j, std::int64_t k);

  const RtmModel& model_;
  RtmLatticeSpacing spacing_;
  std::unordered_map<std::uint64_t, Eigen::Vector3d> nodes_;
};

}  // namespace strapgrav
