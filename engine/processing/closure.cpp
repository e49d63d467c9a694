#include "engine/processing/closure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/units.hpp"
#include "engine/processing/detail/horizontal_distance.hpp"

namespace strapgrav {

namespace {

StaticEstimate static_estimate(const std::vector<SmoothedEpoch>& e, const TimeInterval& s,
                               const std::vector<ReferenceGravity>& refs, std::string& note) {
  StaticEstimate est;
  est.t0_s = s.t0_s;
  est.t1_s = s.t1_s;
  double sum = 0, lat = 0, lon = 0;
  long n = 0;
  for (const auto& x : e) {
    if (x.nav.time_s < s.t0_s || x.nav.time_s > s.t1_s) continue;
    sum += x.dg_mps2.z();
    lat += x.nav.lat_rad;
    lon += x.nav.lon_rad;
    ++n;
  }
  if (n == 0) {
    note = "no smoothed epochs in a static period";
    return est;
  }
  est.estimate_mgal = sum / static_cast<double>(n) / kMgal_mps2;
  est.lat_deg = lat / static_cast<double>(n) / kDeg_rad;
  est.lon_deg = lon / static_cast<double>(n) / kDeg_rad;
  const ReferenceGravity* r = reference_for(refs, est.lat_deg, est.lon_deg);
  if (r == nullptr) {
    note = "no reference gravity within 1 km of a parking position";
    est.reference_mgal = std::nan("");
    est.dgd_mgal = std::nan("");
    return est;
  }
  est.reference_mgal = r->dg_mgal;
  est.dgd_mgal = est.estimate_mgal - r->dg_mgal;
  return est;
}

}  // namespace

Closure compute_closure(const std::vector<SmoothedEpoch>& e, const std::vector<TimeInterval>& statics,
                        const std::vector<ReferenceGravity>& refs) {
  // Closure from the first and the last static period.
  Closure cl;
  double tmin = std::numeric_limits<double>::infinity(), tmax = -tmin;
  for (const auto& x : e)
    if (std::isfinite(x.temp_c)) {
      tmin = std::min(tmin, x.temp_c);
      tmax = std::max(tmax, x.temp_c);
    }
  if (std::isfinite(tmin)) {
    cl.sensor_temp_min_c = tmin;
    cl.sensor_temp_max_c = tmax;
  }
  cl.pre.dgd_mgal = std::nan("");
  if (statics.size() >= 2) {
    std::string note;
    cl.pre = static_estimate(e, statics.front(), refs, note);
    cl.post = static_estimate(e, statics.back(), refs, note);
    cl.duration_h = (0.5 * (cl.post.t0_s + cl.post.t1_s) - 0.5 * (cl.pre.t0_s + cl.pre.t1_s)) / 3600.0;
    cl.closure_mgal = cl.post.dgd_mgal - cl.pre.dgd_mgal;
    cl.valid = note.empty();
    cl.note = note;
    // Without a reference gravity the error of closure at one parking
    // position is still the change of the estimate: the reference, whatever
    // it is, is the same for both periods and cancels.
    if (!cl.valid && std::isfinite(cl.pre.estimate_mgal) && std::isfinite(cl.post.estimate_mgal) &&
        std::isnan(cl.pre.reference_mgal) && std::isnan(cl.post.reference_mgal) &&
        detail::horizontal_distance_m(cl.pre.lat_deg, cl.pre.lon_deg, cl.post.lat_deg, cl.post.lon_deg) <=
            kParkingRadius_m) {
      cl.closure_mgal = cl.post.estimate_mgal - cl.pre.estimate_mgal;
      cl.valid = true;
      cl.relative = true;
      cl.note = "relative closure: no reference gravity, both static periods at one parking position";
    }
    cl.drift_mgal_per_h = cl.closure_mgal / cl.duration_h;
  } else {
    cl.note = "fewer than two static periods (pre- and post-flight) found";
  }
  return cl;
}

nlohmann::json to_json(const Closure& c) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  auto st = [&](const StaticEstimate& s) {
    return nlohmann::json{{"t0", s.t0_s}, {"t1", s.t1_s}, {"dgd_mgal", num(s.dgd_mgal)},
                          {"estimate_mgal", num(s.estimate_mgal)}, {"reference_mgal", num(s.reference_mgal)}};
  };
  nlohmann::json j{{"pre", st(c.pre)},
                   {"post", st(c.post)},
                   {"closure_mgal", c.valid ? num(c.closure_mgal) : nlohmann::json(nullptr)},
                   {"duration_h", num(c.duration_h)},
                   {"drift_mgal_per_h", c.valid ? num(c.drift_mgal_per_h) : nlohmann::json(nullptr)},
                   {"sensor_temp_min_c", num(c.sensor_temp_min_c)},
                   {"sensor_temp_max_c", num(c.sensor_temp_max_c)},
                   {"valid", c.valid},
                   {"relative", c.relative}};
  if (!c.note.empty()) j["note"] = c.note;
  return j;
}

}  // namespace strapgrav
