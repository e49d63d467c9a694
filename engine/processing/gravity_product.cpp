#include "engine/processing/gravity_product.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "engine/core/units.hpp"
#include "engine/math/lowpass.hpp"
#include "engine/processing/cross_coupling_variance.hpp"
#include "engine/processing/held_bias_variance.hpp"
#include "engine/processing/interval_mean.hpp"

namespace strapgrav {

namespace {

/// The output grid: whole multiples of the output interval, each with its
/// bracketing epoch (for positions and raw values).
struct OutputGrid {
  const std::vector<SmoothedEpoch>& e;  ///< the epochs the product is built from
  std::vector<double> t;                ///< output times, s
  std::vector<std::size_t> below;       ///< epoch at or before each output time

  OutputGrid(const std::vector<SmoothedEpoch>& epochs, double rate_hz) : e(epochs) {
    const double step = 1.0 / rate_hz;
    for (double x = std::ceil(e.front().nav.time_s / step) * step; x <= e.back().nav.time_s; x += step)
      t.push_back(x);
    // Bracketing epoch of each output time (for positions and raw values).
    below.resize(t.size());
    std::size_t j = 0;
    for (std::size_t o = 0; o < t.size(); ++o) {
      while (j + 2 < e.size() && e[j + 1].nav.time_s <= t[o]) ++j;
      below[o] = j;
    }
  }

  /// A quantity of the epochs, linearly interpolated at output time o.
  template <class Get>
  [[nodiscard]] auto interp(std::size_t o, Get&& get) const {
    const SmoothedEpoch& a = e[below[o]];
    const SmoothedEpoch& b = e[below[o] + 1];
    const double u = std::clamp((t[o] - a.nav.time_s) / (b.nav.time_s - a.nav.time_s), 0.0, 1.0);
    return get(a) + u * (get(b) - get(a));
  }
};

/// δg and its σ at the output times, per component N, E, D, mGal.
struct ProductSeries {
  std::array<std::vector<double>, 3> dg;  ///< δg
  std::array<std::vector<double>, 3> sd;  ///< 1-σ
};

/// Low-passes each component at the output times (interpolates it when
/// raw); static periods are cut out of the airborne series (NaN) so that
/// ground values do not leak into it.
ProductSeries lowpass_series(const OutputGrid& grid, const std::vector<TimeInterval>& statics,
                             const ProcessingConfig& c, const std::vector<LowpassSigmaSample>& lowpassed_sigma) {
  const std::vector<SmoothedEpoch>& e = grid.e;
  const std::vector<double>& t_out = grid.t;
  auto parked = [&](double t) {
    for (const auto& st : statics)
      if (st.contains(t)) return true;
    return false;
  };
  ProductSeries out;
  std::vector<double> t_in(e.size());
  for (std::size_t i = 0; i < e.size(); ++i) t_in[i] = e[i].nav.time_s;
  for (int k = 0; k < 3; ++k) {
    auto& d = out.dg[static_cast<std::size_t>(k)];
    auto& q = out.sd[static_cast<std::size_t>(k)];
    if (c.raw) {
      for (std::size_t o = 0; o < t_out.size(); ++o) {
        d.push_back(grid.interp(o, [k](const SmoothedEpoch& x) { return x.dg_mps2[k] / kMgal_mps2; }));
        q.push_back(grid.interp(o, [k](const SmoothedEpoch& x) { return x.sdg_mps2[k] / kMgal_mps2; }));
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
  return out;
}

/// σ of the held vertical product: the measurements fix the sum
/// δg_D − (C_b^n b_a)_D (its σ is sd_down); holding the bias at its
/// pre-flight value adds the bias change since then, which no in-flight
/// measurement sees (held_bias_variance.hpp: the random walk and the
/// profile's thermal drift), and the z accelerometer's cross-coupling to the
/// change of horizontal specific force since then (cross_coupling_variance.hpp).
void add_held_bias_variance(std::vector<double>& sd_down, const OutputGrid& grid,
                            const std::vector<TimeInterval>& statics, const ProcessingConfig& c,
                            bool closure_valid) {
  const bool bridge = c.drift_correction && closure_valid;
  const std::vector<double> bias_mps2 = held_bias_sigma_mps2(grid.e, grid.t, statics, c.imu, bridge);
  const std::vector<double> coupling_mps2 =
      cross_coupling_sigma_mps2(grid.e, grid.t, statics, c.imu, c.filter_length_s, bridge);
  for (std::size_t o = 0; o < grid.t.size(); ++o) {
    double& s = sd_down[o];
    const double x = bias_mps2[o] / kMgal_mps2, y = coupling_mps2[o] / kMgal_mps2;
    if (std::isfinite(s)) s = std::sqrt(s * s + x * x + y * y);
  }
}

/// The rows of gravity.csv, with the level tie and the optional linear
/// drift correction; `track` gets the velocity at each row (for the lines).
std::vector<ProductRow> product_rows(const OutputGrid& grid, const ProductSeries& p, const Closure& cl,
                                     const ProcessingConfig& c, std::vector<TrackSample>& track) {
  const std::vector<double>& t_out = grid.t;
  const auto& dg = p.dg;
  const auto& sd = p.sd;
  std::vector<ProductRow> rows;
  for (std::size_t o = 0; o < t_out.size(); ++o) {
    ProductRow r;
    r.time_s = t_out[o];
    r.lat_deg = grid.interp(o, [](const SmoothedEpoch& x) { return x.nav.lat_rad; }) / kDeg_rad;
    r.lon_deg = grid.interp(o, [](const SmoothedEpoch& x) { return x.nav.lon_rad; }) / kDeg_rad;
    r.h_m = grid.interp(o, [](const SmoothedEpoch& x) { return x.nav.h_m; });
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
    rows.push_back(r);
    track.push_back({r.time_s, grid.interp(o, [](const SmoothedEpoch& x) { return x.nav.vel_ned_mps.x(); }),
                     grid.interp(o, [](const SmoothedEpoch& x) { return x.nav.vel_ned_mps.y(); }),
                     grid.interp(o, [](const SmoothedEpoch& x) { return x.nav.vel_ned_mps.z(); })});
  }
  return rows;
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
    const double mean = interval_mean(epochs, statics.front(), [&](std::size_t i) { return vertical_bias(epochs[i]); });
    if (!std::isnan(mean)) b0 = mean;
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
  const OutputGrid grid(e, c.output_rate_hz);
  ProductSeries series = lowpass_series(grid, statics, c, lowpassed_sigma);
  out.closure = compute_closure(e, statics, c.reference);
  if (c.hold_vertical_bias && !c.raw) add_held_bias_variance(series.sd[2], grid, statics, c, out.closure.valid);
  std::vector<TrackSample> track;
  out.rows = product_rows(grid, series, out.closure, c, track);
  out.lines = summarize_lines(track, c.lines, c.line_plan, out.rows, &out.line_plan);
  return out;
}

}  // namespace strapgrav
