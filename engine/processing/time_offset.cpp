// The IMU/GNSS time offset from the specific-force magnitude (see time_offset.hpp).
#include "engine/processing/time_offset.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "engine/core/error.hpp"
#include "engine/earth/earth.hpp"

namespace strapgrav {

namespace {

/// A uniform time grid: sample i is at t0_s + i·dt_s.
struct Grid {
  double t0_s = 0.0;   ///< first sample, s
  double dt_s = 0.1;   ///< spacing, s
  std::size_t n = 0;   ///< samples
};

/// IMU |f| on the grid: the increments binned by the middle of their
/// interval, |Σ Δv| / Σ Δt per bin (the body rotates < 1° in a bin, so the
/// sum in the body frame is the mean specific force). NaN where a bin holds
/// less than half its span of data.
std::vector<double> imu_signal(const std::vector<ImuSample>& imu, const Grid& g) {
  std::vector<double> out(g.n, kNaN);
  // Bin b spans [t0 + (b − ½)·dt, t0 + (b + ½)·dt); the samples are in time
  // order, so the bin only moves forward and its sums stay in registers
  // until it is done (this loop is most of the cost: 6.5 million samples on
  // a 6-h 300-Hz flight).
  std::size_t b = 0;
  double bin_end = g.t0_s + 0.5 * g.dt_s;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double span = 0.0;
  auto close_bin = [&] {
    if (span > 0.5 * g.dt_s) out[b] = sum.norm() / span;
    sum.setZero();
    span = 0.0;
    ++b;
    bin_end = g.t0_s + (static_cast<double>(b) + 0.5) * g.dt_s;
  };
  const double first_s = g.t0_s - 0.5 * g.dt_s;
  for (std::size_t i = 1; i < imu.size(); ++i) {
    const double dt = imu[i].time_s - imu[i - 1].time_s;
    const double mid = imu[i].time_s - 0.5 * dt;
    if (mid < first_s) continue;
    while (mid >= bin_end && b < g.n) close_bin();
    if (b >= g.n) break;
    sum += imu[i].dv_mps;
    span += dt;
  }
  if (b < g.n) close_bin();
  return out;
}

/// NED offset of fix b from fix a, m (local radii: the baselines are seconds long).
Eigen::Vector3d ned_step(const GnssFix& a, const GnssFix& b) {
  const earth::Radii r = earth::radii(a.lat_rad);
  return {(r.meridian_m + a.h_m) * (b.lat_rad - a.lat_rad),
          (r.prime_vertical_m + a.h_m) * std::cos(a.lat_rad) * std::remainder(b.lon_rad - a.lon_rad, 2.0 * M_PI),
          -(b.h_m - a.h_m)};
}

/// GNSS |f| at each fix (NaN where it cannot be differenced): v̇ from the
/// velocities of the fixes about `span` before and after, or from second
/// differences of the positions when a fix has no velocity; then
/// f = v̇ + (2ω_ie + ω_en) × v − γ (Groves 2013 eq. 5.54).
std::vector<double> gnss_specific_force(const std::vector<GnssFix>& gnss, const TimeOffsetOptions& o) {
  const std::size_t n = gnss.size();
  std::vector<double> out(n, kNaN);
  if (n == 0) return out;
  // Normal gravity at the first fix with its vertical gradient (−3.1e-6 s⁻²):
  // the latitude changes it by less than 1e-3 m/s² over a survey, a slow
  // trend the correlation does not see, and GeographicLib per fix would
  // double the cost.
  const double lat0 = gnss.front().lat_rad, h0 = gnss.front().h_m;
  const Eigen::Vector3d gamma0 = earth::normal_gravity_ned(lat0, h0);
  const Eigen::Vector3d dgamma_dh = (earth::normal_gravity_ned(lat0, h0 + 1000.0) - gamma0) / 1000.0;
  std::size_t lo = 0, hi = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = gnss[i].time_s;
    while (lo + 1 < i && gnss[lo + 1].time_s <= t - o.difference_span_s) ++lo;
    if (hi < i) hi = i;
    while (hi + 1 < n && gnss[hi].time_s < t + o.difference_span_s) ++hi;
    const GnssFix& a = gnss[lo];
    const GnssFix& b = gnss[hi];
    const double ta = t - a.time_s, tb = b.time_s - t;
    if (!(ta >= o.difference_span_s && tb >= o.difference_span_s)) continue;
    if (ta > o.difference_span_s + o.max_gap_s || tb > o.difference_span_s + o.max_gap_s) continue;
    Eigen::Vector3d acc, vel;
    if (a.has_velocity() && b.has_velocity() && gnss[i].has_velocity()) {
      acc = (b.vel_ned_mps - a.vel_ned_mps) / (ta + tb);
      vel = gnss[i].vel_ned_mps;
    } else {
      const Eigen::Vector3d before = ned_step(a, gnss[i]) / ta, after = ned_step(gnss[i], b) / tb;
      acc = (after - before) / (0.5 * (ta + tb));
      vel = (ta * before + tb * after) / (ta + tb);
    }
    const Eigen::Vector3d f = acc + earth::coriolis_ned(gnss[i].lat_rad, gnss[i].h_m, vel) - gamma0 -
                              dgamma_dh * (gnss[i].h_m - h0);
    out[i] = f.norm();
  }
  return out;
}

/// The GNSS |f| interpolated linearly onto the grid (NaN across a gap or a
/// fix without a value).
std::vector<double> gnss_signal(const std::vector<GnssFix>& gnss, const Grid& g, const TimeOffsetOptions& o) {
  const std::vector<double> f = gnss_specific_force(gnss, o);
  std::vector<double> out(g.n, kNaN);
  std::size_t j = 0;
  for (std::size_t k = 0; k < g.n; ++k) {
    const double t = g.t0_s + static_cast<double>(k) * g.dt_s;
    while (j + 1 < gnss.size() && gnss[j + 1].time_s < t) ++j;
    if (j + 1 >= gnss.size() || gnss[j].time_s > t) continue;
    const double t0 = gnss[j].time_s, t1 = gnss[j + 1].time_s;
    if (t1 - t0 > o.max_gap_s || std::isnan(f[j]) || std::isnan(f[j + 1])) continue;
    const double w = (t - t0) / (t1 - t0);
    out[k] = (1.0 - w) * f[j] + w * f[j + 1];
  }
  return out;
}

/// Centred moving average over 2·half + 1 samples of the valid ones; NaN
/// where fewer than half the window is valid. Zero phase, so it shifts
/// neither signal.
std::vector<double> moving_average(const std::vector<double>& x, std::size_t half) {
  const std::size_t n = x.size();
  std::vector<double> sum(n + 1, 0.0), cnt(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const bool ok = !std::isnan(x[i]);
    sum[i + 1] = sum[i] + (ok ? x[i] : 0.0);
    cnt[i + 1] = cnt[i] + (ok ? 1.0 : 0.0);
  }
  std::vector<double> out(n, kNaN);
  const double need = static_cast<double>(half) + 0.5;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i >= half ? i - half : 0, b = std::min(n, i + half + 1);
    const double c = cnt[b] - cnt[a];
    if (c >= need) out[i] = (sum[b] - sum[a]) / c;
  }
  return out;
}

/// Means of blocks of `factor` samples (NaN where fewer than half are valid);
/// block k is centred at sample k·factor + (factor − 1)/2.
std::vector<double> block_means(const std::vector<double>& x, std::size_t factor) {
  std::vector<double> out(x.size() / factor, kNaN);
  for (std::size_t k = 0; k < out.size(); ++k) {
    double s = 0.0;
    std::size_t c = 0;
    for (std::size_t i = k * factor; i < (k + 1) * factor; ++i)
      if (!std::isnan(x[i])) {
        s += x[i];
        ++c;
      }
    if (2 * c >= factor) out[k] = s / static_cast<double>(c);
  }
  return out;
}

/// A signal as values with the mean removed (0 where missing) and a 0/1 mask,
/// so that the correlation loops have no branches.
struct Masked {
  std::vector<double> v;  ///< value − mean, 0 where missing
  std::vector<double> w;  ///< 1 where valid
  std::size_t valid = 0;  ///< valid samples
  double sd = 0.0;        ///< standard deviation of the valid samples
};

Masked masked(const std::vector<double>& x) {
  Masked m;
  double s = 0.0;
  for (double v : x)
    if (!std::isnan(v)) {
      s += v;
      ++m.valid;
    }
  const double mean = m.valid ? s / static_cast<double>(m.valid) : 0.0;
  m.v.assign(x.size(), 0.0);
  m.w.assign(x.size(), 0.0);
  double ss = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isnan(x[i])) {
      m.v[i] = x[i] - mean;
      m.w[i] = 1.0;
      ss += m.v[i] * m.v[i];
    }
  m.sd = m.valid > 1 ? std::sqrt(ss / static_cast<double>(m.valid - 1)) : 0.0;
  return m;
}

/// Pearson correlation of x[t] and y[t + lag] over the samples valid in both
/// (NaN with fewer than min_common of them).
double correlation_at(const Masked& x, const Masked& y, long lag, std::size_t min_common) {
  const long n = static_cast<long>(x.v.size());
  const long a = std::max(0L, -lag), b = std::min(n, n - lag);
  // Two sets of sums over alternate samples: the loop is bound by the
  // latency of the additions, not by their number.
  struct Sums {
    double c = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    void add(double xv, double xw, double yv, double yw) {
      // v is 0 where its own sample is missing: masking by the other's w suffices.
      const double u = xv * yw, v = yv * xw;
      c += xw * yw;
      sx += u;
      sy += v;
      sxx += u * u;
      syy += v * v;
      sxy += u * v;
    }
  } s0, s1;
  const double* xv = x.v.data() + a;
  const double* xw = x.w.data() + a;
  const double* yv = y.v.data() + a + lag;
  const double* yw = y.w.data() + a + lag;
  const long m = b - a;
  long t = 0;
  for (; t + 1 < m; t += 2) {
    s0.add(xv[t], xw[t], yv[t], yw[t]);
    s1.add(xv[t + 1], xw[t + 1], yv[t + 1], yw[t + 1]);
  }
  if (t < m) s0.add(xv[t], xw[t], yv[t], yw[t]);
  const double cc = s0.c + s1.c, sxs = s0.sx + s1.sx, sys = s0.sy + s1.sy;
  if (cc < static_cast<double>(min_common)) return kNaN;
  const double vx = s0.sxx + s1.sxx - sxs * sxs / cc, vy = s0.syy + s1.syy - sys * sys / cc;
  if (!(vx > 0.0 && vy > 0.0)) return kNaN;
  return (s0.sxy + s1.sxy - sxs * sys / cc) / std::sqrt(vx * vy);
}

/// The coarse search: the correlation at every whole lag of ±max_lag
/// samples, the best one, and whether another maximum outside its main lobe
/// (where the curve stays above half the peak) comes close to it.
struct CoarsePeak {
  long lag = 0;                 ///< samples
  double r = kNaN;              ///< correlation there
  double secondary = kNaN;      ///< best correlation outside the main lobe
  bool at_limit = false;        ///< the best lag is the end of the search
};

CoarsePeak coarse_peak(const Masked& x, const Masked& y, long max_lag, std::size_t min_common) {
  std::vector<double> r(static_cast<std::size_t>(2 * max_lag + 1), kNaN);
  CoarsePeak p;
  std::size_t best = 0;
  for (long k = -max_lag; k <= max_lag; ++k) {
    const auto i = static_cast<std::size_t>(k + max_lag);
    r[i] = correlation_at(x, y, k, min_common);
    if (!std::isnan(r[i]) && (std::isnan(p.r) || r[i] > p.r)) {
      p.r = r[i];
      best = i;
    }
  }
  if (std::isnan(p.r)) return p;
  p.lag = static_cast<long>(best) - max_lag;
  p.at_limit = best == 0 || best + 1 == r.size();
  std::size_t lo = best, hi = best;
  while (lo > 0 && r[lo - 1] > 0.5 * p.r) --lo;
  while (hi + 1 < r.size() && r[hi + 1] > 0.5 * p.r) ++hi;
  for (std::size_t i = 0; i < r.size(); ++i)
    if ((i < lo || i > hi) && !std::isnan(r[i]) && (std::isnan(p.secondary) || r[i] > p.secondary))
      p.secondary = r[i];
  return p;
}

/// The offset refined on the fine grid around the coarse lag (in fine
/// samples): the best lag within ±window and a parabola through it and its
/// neighbours, s.
double refine(const Masked& x, const Masked& y, long centre, long window, long max_lag, std::size_t min_common,
              double dt_s, double* r_peak) {
  const long a = std::max(-max_lag, centre - window), b = std::min(max_lag, centre + window);
  std::vector<double> r;
  for (long k = a; k <= b; ++k) r.push_back(correlation_at(x, y, k, min_common));
  std::size_t best = 0;
  for (std::size_t i = 1; i < r.size(); ++i)
    if (!std::isnan(r[i]) && (std::isnan(r[best]) || r[i] > r[best])) best = i;
  *r_peak = r[best];
  double frac = 0.0;
  if (best > 0 && best + 1 < r.size() && !std::isnan(r[best - 1]) && !std::isnan(r[best + 1])) {
    const double den = r[best - 1] - 2.0 * r[best] + r[best + 1];
    if (den < 0.0) frac = std::clamp(0.5 * (r[best - 1] - r[best + 1]) / den, -0.5, 0.5);
  }
  return (static_cast<double>(a + static_cast<long>(best)) + frac) * dt_s;
}

}  // namespace

TimeOffsetEstimate estimate_time_offset(const std::vector<ImuSample>& imu, const std::vector<GnssFix>& gnss,
                                        const TimeOffsetOptions& o) {
  TimeOffsetEstimate e;
  if (imu.size() < 2 || gnss.size() < 3) {
    e.note = "too few IMU samples or GNSS fixes";
    return e;
  }
  Grid g;
  g.dt_s = 1.0 / o.rate_hz;
  g.t0_s = std::max(imu.front().time_s, gnss.front().time_s);
  const double t1 = std::min(imu.back().time_s, gnss.back().time_s);
  if (t1 > g.t0_s) g.n = static_cast<std::size_t>((t1 - g.t0_s) / g.dt_s) + 1;
  const auto per_s = static_cast<std::size_t>(std::lround(o.rate_hz));
  const auto max_lag_coarse = static_cast<long>(std::lround(o.max_lag_s));
  if (g.n < per_s * static_cast<std::size_t>(4 * max_lag_coarse + 60)) {
    e.note = "the common span of IMU and GNSS is too short for the search (needs 4 × " +
             std::to_string(max_lag_coarse) + " s + 1 min)";
    return e;
  }
  const auto half = static_cast<std::size_t>(std::lround(0.5 * o.smooth_s * o.rate_hz));
  const std::vector<double> xi = moving_average(imu_signal(imu, g), half);
  const std::vector<double> yg = moving_average(gnss_signal(gnss, g, o), half);

  // Coarse: 1-s means over ±max_lag_s.
  const Masked xc = masked(block_means(xi, per_s)), yc = masked(block_means(yg, per_s));
  if (!(yc.sd >= o.min_signal_mps2)) {
    e.note = "no motion in the GNSS track to compare (specific force varies by " + std::to_string(yc.sd) +
             " m/s² RMS)";
    return e;
  }
  const std::size_t min_common = static_cast<std::size_t>(2 * max_lag_coarse);
  const CoarsePeak p = coarse_peak(xc, yc, max_lag_coarse, min_common);
  if (std::isnan(p.r) || p.at_limit) {
    e.peak_correlation = p.r;
    e.note = "no correlation peak within ±" + std::to_string(max_lag_coarse) + " s";
    return e;
  }
  // Fine: the 10-Hz signals within ±2 s of the coarse lag (the 1-s search
  // finds the peak to ±0.5 s).
  const Masked xf = masked(xi), yf = masked(yg);
  double r = kNaN;
  const long fine_max = max_lag_coarse * static_cast<long>(per_s);
  const double offset = refine(xf, yf, p.lag * static_cast<long>(per_s), 2 * static_cast<long>(per_s), fine_max,
                               min_common * per_s, g.dt_s, &r);
  e.peak_correlation = r;
  char buf[160];
  if (!(r >= o.min_correlation)) {
    std::snprintf(buf, sizeof buf, "the motion signals correlate at most %.2f (at %.1f s; %.2f needed)", r, offset,
                  o.min_correlation);
    e.note = buf;
    return e;
  }
  if (p.secondary >= o.max_secondary_ratio * p.r) {
    std::snprintf(buf, sizeof buf, "ambiguous: a second correlation maximum (%.2f) nearly as high as the peak (%.2f at %.1f s)",
                  p.secondary, p.r, offset);
    e.note = buf;
    return e;
  }
  e.determinable = true;
  e.offset_s = offset;
  return e;
}

void check_time_offset(const TimeOffsetEstimate& e, double applied_s) {
  if (!e.determinable || std::abs(e.offset_s) <= kMaxTimeOffset_s) return;
  char buf[640];
  const char* after = applied_s != 0.0 ? " after the configured gnss.time_offset_s" : "";
  std::snprintf(buf, sizeof buf,
                "process: IMU and GNSS disagree in time: the GNSS time stamps are %.2f s %s than the IMU's for the "
                "same motion%s (estimated from the specific force of both, peak correlation %.2f; more than %.1f s "
                "is refused). A GNSS file in UTC where GPS time belongs is 18 s early. Fix the time base of the "
                "files, or set \"gnss\": {\"time_offset_s\": %.2f} in the processing config (added to the GNSS "
                "times) if the offset is known",
                std::abs(e.offset_s), e.offset_s > 0.0 ? "later" : "earlier", after, e.peak_correlation,
                kMaxTimeOffset_s, applied_s - e.offset_s);
  throw InputError(buf);
}

}  // namespace strapgrav
