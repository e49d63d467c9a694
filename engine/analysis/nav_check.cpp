#include "engine/analysis/nav_check.hpp"

#include <cmath>

#include "engine/earth/earth.hpp"
#include "engine/nav/mechanization.hpp"

namespace strapgrav {

NavErrors navigation_errors(const NavState& est, const NavState& truth) {
  NavErrors e;
  e.time_s = truth.time_s;
  const auto r = earth::radii(truth.lat_rad);
  e.pos_ned_m = {(est.lat_rad - truth.lat_rad) * (r.meridian_m + truth.h_m),
                 (est.lon_rad - truth.lon_rad) * (r.prime_vertical_m + truth.h_m) * std::cos(truth.lat_rad),
                 -(est.h_m - truth.h_m)};
  e.vel_ned_mps = est.vel_ned_mps - truth.vel_ned_mps;
  e.att_rad = earth::quaternion_to_rotation_vector(est.q_nb * truth.q_nb.conjugate());
  return e;
}

NavCheckResult check_navigation(const NavState& initial, const std::vector<ImuSample>& imu,
                                const std::vector<NavState>& truth, const GravityModel& gravity) {
  NavCheckResult res;
  Strapdown nav(initial, gravity);
  std::size_t j = 0;
  for (const ImuSample& s : imu) {
    const NavState& st = nav.update(s);
    ++res.epochs;
    while (j < truth.size() && truth[j].time_s < s.time_s - 1e-6) ++j;
    if (j < truth.size() && std::abs(truth[j].time_s - s.time_s) <= 1e-6) {
      const NavErrors e = navigation_errors(st, truth[j]);
      res.final = e;
      res.max_abs.pos_ned_m = res.max_abs.pos_ned_m.cwiseMax(e.pos_ned_m.cwiseAbs());
      res.max_abs.vel_ned_mps = res.max_abs.vel_ned_mps.cwiseMax(e.vel_ned_mps.cwiseAbs());
      res.max_abs.att_rad = res.max_abs.att_rad.cwiseMax(e.att_rad.cwiseAbs());
      ++res.compared;
    }
  }
  if (!imu.empty()) res.duration_s = imu.back().time_s - initial.time_s;
  return res;
}

}  // namespace strapgrav
