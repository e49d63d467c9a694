#include "engine/processing/detail/horizontal_distance.hpp"

#include "engine/core/units.hpp"
#include "engine/earth/earth.hpp"

namespace strapgrav::detail {

double horizontal_distance_m(double lat0_deg, double lon0_deg, double lat1_deg, double lon1_deg) {
  const earth::Geodetic a{lat0_deg * kDeg_rad, lon0_deg * kDeg_rad, 0.0}, b{lat1_deg * kDeg_rad, lon1_deg * kDeg_rad, 0.0};
  return earth::ned_offset(a, b).head<2>().norm();
}

}  // namespace strapgrav::detail
