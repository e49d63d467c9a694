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
#include <string>
#include <string_view>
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

/**
 * @brief What a stored lattice is valid for: a hash (FNV-1a, 64 bit) of the
 *        model's fine heights, grid, reference width, density, radius and
 *        scheme factors, and of the lattice spacing, as hex text. A DEM tile
 *        flown again (another flight of a campaign) gives the same key.
 */
[[nodiscard]] std::string rtm_cache_key(const RtmModel& model, RtmLatticeSpacing spacing);

/// The lazily filled lattice of one RTM model (the model must outlive it).
class RtmLatticeCache {
 public:
  /// A cache of `model` on the lattice `spacing`.
  RtmLatticeCache(const RtmModel& model, RtmLatticeSpacing spacing);

  /// The RTM effect at a point, NED, mGal, interpolated from the lattice
  /// (the 8 surrounding nodes, computed on first use).
  [[nodiscard]] Eigen::Vector3d effect_mgal(double lat_deg, double lon_deg, double h_m);

  /// Nodes computed (or loaded) so far.
  [[nodiscard]] std::size_t nodes() const { return nodes_.size(); }

  /**
   * @brief The nodes as bytes: "strapgrav-rtm-lattice 1\n", the key and a
   *        newline, a uint64 count, then per node three int64 indices and
   *        three float64 components (mGal), host byte order (x86-64: little
   *        endian).
   */
  [[nodiscard]] std::string serialize() const;

  /**
   * @brief Adds the nodes of serialize()'s bytes when they are of this
   *        model and lattice (the same key) and complete.
   * @return false (nothing added) for another key, another version or a
   *         truncated file: a cache is an optimisation, never an input error
   */
  bool deserialize(std::string_view bytes);

 private:
  const Eigen::Vector3d& node(std::int64_t i, std::int64_t j, std::int64_t k);

  const RtmModel& model_;
  RtmLatticeSpacing spacing_;
  std::string key_;
  std::unordered_map<std::uint64_t, Eigen::Vector3d> nodes_;
};

}  // namespace strapgrav
