#include "engine/processing/reference_gravity.hpp"

#include "engine/processing/detail/horizontal_distance.hpp"

namespace strapgrav {

const ReferenceGravity* reference_for(const std::vector<ReferenceGravity>& refs, double lat_deg,
                                      double lon_deg) {
  const ReferenceGravity* best = nullptr;
  double best_d = kParkingRadius_m;
  for (const auto& r : refs) {
    const double d = detail::horizontal_distance_m(lat_deg, lon_deg, r.lat_deg, r.lon_deg);
    if (d <= best_d) {
      best_d = d;
      best = &r;
    }
  }
  return best;
}

}  // namespace strapgrav
