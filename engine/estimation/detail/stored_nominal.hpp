/**
 * @file stored_nominal.hpp
 * @brief The total state the gravity filter stores with each smoother epoch,
 *        as raw doubles, and its packing: an internal of GravityFilter.
 */
#pragma once

#include <cstdint>

#include "engine/core/types.hpp"
#include "engine/nav/error_state.hpp"

namespace strapgrav {

namespace detail {
/// The total state stored with each smoother epoch (raw doubles).
struct StoredNominal {
  double time_s;              ///< epoch, GPS s
  double lat_rad;             ///< latitude
  double lon_rad;             ///< longitude
  double h_m;                 ///< ellipsoidal height
  double vel[3];              ///< velocity N, E, D
  double q[4];                ///< attitude quaternion w, x, y, z
  double aux[kNumAuxStates];  ///< AuxiliaryState::to_vector()
  std::uint8_t measurements;  ///< MeasurementKind bits of the epoch
};

/// The record of a navigation state, its auxiliary state and the
/// MeasurementKind bits of the epoch.
[[nodiscard]] StoredNominal pack_nominal(const NavState& nav, const AuxiliaryState& aux,
                                         std::uint8_t flags);

/// The navigation and auxiliary state of a record (the inverse of pack_nominal).
void unpack_nominal(const StoredNominal& s, NavState& nav, AuxiliaryState& aux);
}  // namespace detail

}  // namespace strapgrav
