#include "engine/processing/gravity_product.hpp"
#include "engine/core/units.hpp"

#include <array>
#include <cmath>
#include <limits>

#include <algorithm>

#include "engine/formats/csv.hpp"
#include "engine/earth/earth.hpp"
#include "engine/math/lowpass.hpp"

namespace strapgrav {

namespace {
/// Two static periods closer than this are at one parking position (as
/// reference_for() takes a reference within 1 km).
constexpr double kSameParking_m = 1000.0;

double distance_m(double lat0, double lon0, double lat1, double lon1) {
  const earth::Geodetic a{lat0 * kDeg_rad, lon0 * kDeg_rad, 0.0}, b{lat1 * kDeg_rad, lon1 * kDeg_rad, 0.0};
  return earth::ned_offset(a, b).head<2>().norm();
}
}  // namespace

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

const ReferenceGravity* reference_for(const std::vector<ReferenceGravity>& refs, double lat_deg,
                                      double lon_deg) {
  const ReferenceGravity* best = nullptr;
  double best_d = 1000.0;
  for (const auto& r : refs) {
    const double d = distance_m(lat_deg, lon_deg, r.lat_deg, r.lon_deg);
    if (d <= best_d) {
      best_d = d;
      best = &r;
    }
  }
  return best;
}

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

std::vector<SmoothedEpoch> hold_vertical_bias(const std::vector<SmoothedEpoch>& epochs,
                                              const std::vector<TimeInterval>& statics) {
  // The mechanization senses f̃ − b̂ and adds γ + δĝ, so the vertical
  // acceleration depends on δĝ_D − (C_b^n b̂)_D only: moving b̂ by Δ and
  // δĝ_D by (C_b^n Δ)_D leaves every measurement unchanged. In flight no
  // measurement tells the two apart (METHODS.md, system analysis: bias
  // changes during the lines are almost undetectable), so the filter's split
  // is made by the priors alone. The held product keeps the bias at its
  // value on the pre-flight static period, where the reference gravity
  // fixes the split, and puts every later change into δg_D: the errors of
  // closure then measure the whole bias change, as the linear drift
  // correction assumes.
  auto vertical_bias = [](const SmoothedEpoch& x) {
    return (x.nav.q_nb * x.accel_bias_mps2).z();
  };
  double b0 = vertical_bias(epochs.front());
  if (!statics.empty()) {
    double sum = 0.0;
    long n = 0;
    for (const SmoothedEpoch& x : epochs)
      if (statics.front().contains(x.nav.time_s)) {
        sum += vertical_bias(x);
        ++n;
      }
    if (n > 0) b0 = sum / static_cast<double>(n);
  }
  std::vector<SmoothedEpoch> out = epochs;
  for (SmoothedEpoch& x : out) x.dg_mps2.z() -= vertical_bias(x) - b0;
  return out;
}

GravityProducts build_products(const std::vector<SmoothedEpoch>& epochs,
                               const std::vector<TimeInterval>& statics,
                               const ProcessingConfig& c,
                               const std::vector<LowpassSigmaSample>& lowpassed_sigma) {
  GravityProducts out;
  if (epochs.size() < 2) return out;
  const std::vector<SmoothedEpoch> held = c.hold_vertical_bias ? hold_vertical_bias(epochs, statics) : std::vector<SmoothedEpoch>{};
  const std::vector<SmoothedEpoch>& e = c.hold_vertical_bias ? held : epochs;
  // The output grid: whole multiples of the output interval.
  const double step = 1.0 / c.output_rate_hz;
  std::vector<double> t_out;
  for (double t = std::ceil(e.front().nav.time_s / step) * step; t <= e.back().nav.time_s; t += step)
    t_out.push_back(t);
  // Bracketing epoch of each output time (for positions and raw values).
  std::vector<std::size_t> below(t_out.size());
  {
    std::size_t j = 0;
    for (std::size_t o = 0; o < t_out.size(); ++o) {
      while (j + 2 < e.size() && e[j + 1].nav.time_s <= t_out[o]) ++j;
      below[o] = j;
    }
  }
  auto interp = [&](std::size_t o, auto&& get) {
    const SmoothedEpoch& a = e[below[o]];
    const SmoothedEpoch& b = e[below[o] + 1];
    const double u = std::clamp((t_out[o] - a.nav.time_s) / (b.nav.time_s - a.nav.time_s), 0.0, 1.0);
    return get(a) + u * (get(b) - get(a));
  };
  auto parked = [&](double t) {
    for (const auto& st : statics)
      if (st.contains(t)) return true;
    return false;
  };

  // Low-pass each component at the output times; static periods are cut out
  // of the airborne series (NaN) so that ground values do not leak into it.
  std::vector<double> t_in(e.size());
  for (std::size_t i = 0; i < e.size(); ++i) t_in[i] = e[i].nav.time_s;
  std::array<std::vector<double>, 3> dg, sd;
  for (int k = 0; k < 3; ++k) {
    auto& d = dg[static_cast<std::size_t>(k)];
    auto& q = sd[static_cast<std::size_t>(k)];
    if (c.raw) {
      for (std::size_t o = 0; o < t_out.size(); ++o) {
        d.push_back(interp(o, [k](const SmoothedEpoch& x) { return x.dg_mps2[k] / kMgal_mps2; }));
        q.push_back(interp(o, [k](const SmoothedEpoch& x) { return x.sdg_mps2[k] / kMgal_mps2; }));
      }
      continue;
    }
    std::vector<double> x(e.size()), s(e.size());
    for (std::size_t i = 0; i < e.size(); ++i) {
      const bool cut = parked(e[i].nav.time_s);
      x[i] = cut ? std::nan("") : e[i].dg_mps2[k] / kMgal_mps2;
      s[i] = cut ? std::nan("") : e[i].sdg_mps2[k] / kMgal_mps2;
    }
    d = gaussian_lowpass_times(t_in, x, c.filter_length_s, t_out);
    if (lowpassed_sigma.empty()) {
      q = gaussian_lowpass_times(t_in, s, c.filter_length_s, t_out);
    } else {
      q.resize(t_out.size());
      for (std::size_t o = 0; o < t_out.size(); ++o)
        q[o] = std::isnan(d[o]) ? std::nan("") : interpolate_sigma(lowpassed_sigma, t_out[o])[k] / kMgal_mps2;
    }
  }

  // Closure from the first and the last static period.
  Closure& cl = out.closure;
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
    cl.pre = static_estimate(e, statics.front(), c.reference, note);
    cl.post = static_estimate(e, statics.back(), c.reference, note);
    cl.duration_h = (0.5 * (cl.post.t0_s + cl.post.t1_s) - 0.5 * (cl.pre.t0_s + cl.pre.t1_s)) / 3600.0;
    cl.closure_mgal = cl.post.dgd_mgal - cl.pre.dgd_mgal;
    cl.valid = note.empty();
    cl.note = note;
    // Without a reference gravity the error of closure at one parking
    // position is still the change of the estimate: the reference, whatever
    // it is, is the same for both periods and cancels.
    if (!cl.valid && std::isfinite(cl.pre.estimate_mgal) && std::isfinite(cl.post.estimate_mgal) &&
        std::isnan(cl.pre.reference_mgal) && std::isnan(cl.post.reference_mgal) &&
        distance_m(cl.pre.lat_deg, cl.pre.lon_deg, cl.post.lat_deg, cl.post.lon_deg) <= kSameParking_m) {
      cl.closure_mgal = cl.post.estimate_mgal - cl.pre.estimate_mgal;
      cl.valid = true;
      cl.relative = true;
      cl.note = "relative closure: no reference gravity, both static periods at one parking position";
    }
    cl.drift_mgal_per_h = cl.closure_mgal / cl.duration_h;
  } else {
    cl.note = "fewer than two static periods (pre- and post-flight) found";
  }

  // σ of the held vertical product: the measurements fix the sum
  // δg_D − (C_b^n b_a)_D (its σ is q above); holding the bias at its
  // pre-flight value adds the bias change since then, which no in-flight
  // measurement sees. Under the filter's bias model, a random walk of PSD
  // q_b (imu.accel_bias_rw), that change has the variance q_b·(t − t₀)
  // after the pre-flight mid-time t₀, and q_b·(t − t₀)(t₁ − t)/(t₁ − t₀)
  // (a Brownian bridge) when the linear drift correction ties it to the
  // post-flight period at t₁ too. The 120-s low-pass does not reduce a
  // variance that grows over hours.
  // Without a pre-flight period the bias is held at the first epoch's.
  if (c.hold_vertical_bias && !c.raw) {
    const double qb = c.imu.accel_bias_rw_mps2_per_rts * c.imu.accel_bias_rw_mps2_per_rts;
    const double t0 = statics.empty() ? e.front().nav.time_s
                                      : statics.front().mid_s();
    const double t1 = statics.size() < 2 ? t0 : statics.back().mid_s();
    const bool bridge = c.drift_correction && cl.valid && t1 > t0;
    for (std::size_t o = 0; o < t_out.size(); ++o) {
      const double t = std::clamp(t_out[o], t0, std::max(t0, t1));
      const double var_mps4 = bridge ? qb * (t - t0) * (t1 - t) / (t1 - t0) : qb * (t_out[o] > t0 ? t_out[o] - t0 : 0.0);
      double& s = sd[2][o];
      if (std::isfinite(s)) s = std::sqrt(s * s + var_mps4 / (kMgal_mps2 * kMgal_mps2));
    }
  }

  // Rows, with the optional linear drift correction.
  std::vector<TrackSample> track;
  for (std::size_t o = 0; o < t_out.size(); ++o) {
    ProductRow r;
    r.time_s = t_out[o];
    r.lat_deg = interp(o, [](const SmoothedEpoch& x) { return x.nav.lat_rad; }) / kDeg_rad;
    r.lon_deg = interp(o, [](const SmoothedEpoch& x) { return x.nav.lon_rad; }) / kDeg_rad;
    r.h_m = interp(o, [](const SmoothedEpoch& x) { return x.nav.h_m; });
    r.dg_mgal = {dg[0][o], dg[1][o], dg[2][o]};
    r.sdg_mgal = {sd[0][o], sd[1][o], sd[2][o]};
    // Level tie: the pre-flight static estimate is made to equal its
    // reference (the Z-accelerometer bias and δg_D cannot be told apart on the
    // ground, so the pre-flight reference fixes their split); the optional
    // drift correction then removes the closure linearly in time.
    if (c.tie_to_reference && std::isfinite(cl.pre.dgd_mgal)) r.dg_mgal.z() -= cl.pre.dgd_mgal;
    if (c.drift_correction && cl.valid) {
      const double t_pre = 0.5 * (cl.pre.t0_s + cl.pre.t1_s);
      r.dg_mgal.z() -= cl.drift_mgal_per_h * (r.time_s - t_pre) / 3600.0;
    }
    out.rows.push_back(r);
    track.push_back({r.time_s, interp(o, [](const SmoothedEpoch& x) { return x.nav.vel_ned_mps.x(); }),
                     interp(o, [](const SmoothedEpoch& x) { return x.nav.vel_ned_mps.y(); }),
                     interp(o, [](const SmoothedEpoch& x) { return x.nav.vel_ned_mps.z(); })});
  }

  // Lines.
  for (const DetectedLine& l : detect_lines(track, c.lines)) {
    LineSummary s;
    s.id = l.id;
    s.heading_deg = l.track_deg;
    const ProductRow& a = out.rows[l.first];
    const ProductRow& b = out.rows[l.last];
    s.t_start_s = a.time_s;
    s.t_end_s = b.time_s;
    s.lat0_deg = a.lat_deg;
    s.lon0_deg = a.lon_deg;
    s.lat1_deg = b.lat_deg;
    s.lon1_deg = b.lon_deg;
    s.length_km = 0;
    s.mean_h_m = 0;
    s.mean_mgal.setZero();
    s.rms_mgal.setZero();
    s.mean_sigma_mgal.setZero();
    const double n = static_cast<double>(l.last - l.first + 1);
    for (std::size_t i = l.first; i <= l.last; ++i) {
      ProductRow& r = out.rows[i];
      r.line = l.id;
      s.mean_h_m += r.h_m / n;
      s.mean_mgal += r.dg_mgal / n;
      s.rms_mgal += r.dg_mgal.cwiseAbs2() / n;
      s.mean_sigma_mgal += r.sdg_mgal / n;
      if (i > l.first)
        s.length_km += distance_m(out.rows[i - 1].lat_deg, out.rows[i - 1].lon_deg, r.lat_deg, r.lon_deg) / 1000.0;
    }
    s.rms_mgal = s.rms_mgal.cwiseSqrt();
    out.lines.push_back(s);
  }
  return out;
}

void write_gravity_csv(const std::vector<ProductRow>& rows, const std::string& path) {
  CsvWriter w(path, {"time_s", "lat_deg", "lon_deg", "h_m", "line", "dgn_mgal", "dge_mgal", "dgd_mgal",
                     "sdgn_mgal", "sdge_mgal", "sdgd_mgal"});
  for (const ProductRow& r : rows) {
    w.num(r.time_s);
    w.fixed(r.lat_deg, 9);
    w.fixed(r.lon_deg, 9);
    w.fixed(r.h_m, 3);
    w.text(r.line);
    for (int k = 0; k < 3; ++k) w.fixed(r.dg_mgal[k], 4);
    for (int k = 0; k < 3; ++k) w.fixed(r.sdg_mgal[k], 4);
    w.end_row();
  }
  w.close();
}

std::vector<ProductRow> read_gravity_csv(const std::string& path) {
  CsvReader r(path, {"time_s", "lat_deg", "lon_deg", "h_m", "dgn_mgal", "dge_mgal", "dgd_mgal"},
              {"line", "sdgn_mgal", "sdge_mgal", "sdgd_mgal"});
  std::vector<ProductRow> rows;
  while (r.next()) {
    ProductRow p;
    p.time_s = r.value(0);
    p.lat_deg = r.value(1);
    p.lon_deg = r.value(2);
    p.h_m = r.value(3);
    // Product values may be missing (NaN) where the filter has no support.
    auto opt = [&](std::size_t i) {
      const std::string_view t = r.text(i);
      double v = std::nan("");
      if (!t.empty() && t != "nan" && !parse_double(t, v)) r.fail("not a number: '" + std::string(t) + "'");
      return v;
    };
    p.dg_mgal = {opt(4), opt(5), opt(6)};
    p.line = std::string(r.text(7));
    p.sdg_mgal = {opt(8), opt(9), opt(10)};
    rows.push_back(p);
  }
  return rows;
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

nlohmann::json to_json(const std::vector<LineSummary>& lines) {
  nlohmann::json a = nlohmann::json::array();
  for (const LineSummary& l : lines) {
    auto v3 = [](const Eigen::Vector3d& v) { return nlohmann::json{v.x(), v.y(), v.z()}; };
    a.push_back({{"id", l.id},
                 {"t_start", l.t_start_s},
                 {"t_end", l.t_end_s},
                 {"start", {{"lat_deg", l.lat0_deg}, {"lon_deg", l.lon0_deg}}},
                 {"end", {{"lat_deg", l.lat1_deg}, {"lon_deg", l.lon1_deg}}},
                 {"heading_deg", l.heading_deg},
                 {"length_km", l.length_km},
                 {"mean_h_m", l.mean_h_m},
                 {"mean_dg_mgal", v3(l.mean_mgal)},
                 {"rms_dg_mgal", v3(l.rms_mgal)},
                 {"mean_sigma_mgal", v3(l.mean_sigma_mgal)}});
  }
  return {{"lines", a}};
}

}  // namespace strapgrav
