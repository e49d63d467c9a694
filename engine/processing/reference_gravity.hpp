/**
 * @file reference_gravity.hpp
 * @brief Known gravity at the parking positions (the config's `reference`):
 *        it fixes the split of δg and the accelerometer biases on the ground
 *        and is what the errors of closure are measured against.
 */
#pragma once

#include <cmath>
#include <vector>

namespace strapgrav {

/// A parking position with its known gravity disturbance.
struct ReferenceGravity {
  double lat_deg;  ///< position
  double lon_deg;  ///< position
  double h_m;      ///< ellipsoidal height
  double dg_mgal;  ///< gravity disturbance (down), mGal
  double dgn_mgal = std::nan("");  ///< optional north component (deflection of the vertical), mGal
  double dge_mgal = std::nan("");  ///< optional east component, mGal
};

/// Positions closer than this are one parking position: a reference applies
/// within it (reference_for), two parked periods within it are at one
/// position (the relative closure, closure.hpp), m.
inline constexpr double kParkingRadius_m = 1000.0;

/// The reference that applies to a position: the nearest within
/// kParkingRadius_m (1 km), or nullptr when none does.
[[nodiscard]] const ReferenceGravity* reference_for(const std::vector<ReferenceGravity>& refs,
                                                    double lat_deg, double lon_deg);

}  // namespace strapgrav
