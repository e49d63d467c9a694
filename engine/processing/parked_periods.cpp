#include "engine/processing/parked_periods.hpp"

#include <algorithm>

#include "engine/processing/flight_data.hpp"

namespace strapgrav {

std::vector<TimeInterval> detect_static_periods(const std::vector<GnssFix>& gnss,
                                                double max_speed_mps, double min_duration_s) {
  std::vector<TimeInterval> out;
  std::size_t i = 0;
  const std::size_t n = gnss.size();
  while (i < n) {
    auto still = [&](std::size_t k) {
      return gnss[k].has_velocity() && gnss[k].vel_ned_mps.norm() <= max_speed_mps;
    };
    if (!still(i)) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < n && still(j + 1) && gnss[j + 1].time_s - gnss[j].time_s < 10.0) ++j;
    if (gnss[j].time_s - gnss[i].time_s >= min_duration_s) out.push_back({gnss[i].time_s, gnss[j].time_s});
    i = j + 1;
  }
  return out;
}

std::vector<TimeInterval> find_parked_periods(const std::vector<GnssFix>& gnss, const std::vector<GnssFix>& track,
                                              double max_speed_mps, double min_duration_s) {
  std::vector<TimeInterval> statics = detect_static_periods(track, max_speed_mps, min_duration_s);
  // A track velocity averages over ±kTrackVelocityHalfSpan_s, so a park found
  // from it may reach into the first and last seconds of taxiing: the
  // zero-velocity updates keep that far from its ends.
  if (std::any_of(gnss.begin(), gnss.end(), [](const GnssFix& f) { return !f.has_velocity(); }))
    for (TimeInterval& st : statics) {
      st.t0_s += kTrackVelocityHalfSpan_s;
      st.t1_s -= kTrackVelocityHalfSpan_s;
    }
  return statics;
}

}  // namespace strapgrav
