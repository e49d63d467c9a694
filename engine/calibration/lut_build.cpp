// Building the look-up table: sample errors, regridding, smoothing (see lut_build.hpp).
#include "engine/calibration/lut_build.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "engine/calibration/detail/hold_attitude.hpp"
#include "engine/core/error.hpp"
#include "engine/earth/earth.hpp"

namespace strapgrav {

namespace {

/// Regrid kernel truncation, in bandwidths.
constexpr double kKernelCutoff = 4.0;
/// Ridge on the (bandwidth-scaled) gradient of the local-linear fit,
/// relative to the kernel weight: turns a direction without spread into a
/// local mean instead of a singular system.
constexpr double kRidge = 1e-6;
/// Coordinates within this fraction of a step are one value when the
/// sample spacing is estimated.
constexpr double kSpacingMerge = 0.1;
/// Gaussian smoothing kernel half-width, in σ.
constexpr double kSmoothRadiusSigmas = 3.0;
/// Degree of the local polynomial of the temperature smoothing
/// (smooth_grid): quadratic, because thermal curves bend and the
/// temperature smoothing spans several oven set points (LutOptions::t).
/// In the interior a local cubic has the same equivalent kernel; within 3σ
/// of the table's ends it keeps a cubic exactly but carries more of the
/// lab's wander. Measured (2026-12-22): a cubic (×1.7) thermal bias with
/// 0.1 µg of wander, Chile-like LUT closures 0.58 mGal quadratic, 0.45
/// cubic, 0.48 unsmoothed; the navigation-grade profile (1 µg) on issue 16's
/// cabin flights at 300 Hz, D 0.977 quadratic, 1.012 cubic, 1.124 unsmoothed.
constexpr int kTemperatureSmoothDegree = 2;

const LutAxisOptions& axis_options(const LutOptions& o, char name) {
  switch (name) {
    case 'T': return o.t;
    case 'R': return o.r;
    case 'P': return o.p;
    default: return o.s;
  }
}

/// Grid axes over the core samples (or the given ranges).
std::vector<GridAxis> make_axes(const std::string& letters, const std::vector<std::array<double, 3>>& x,
                                const std::vector<bool>& core, const LutOptions& o) {
  std::vector<GridAxis> axes;
  for (std::size_t k = 0; k < letters.size(); ++k) {
    const LutAxisOptions& a = axis_options(o, letters[k]);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t i = 0; i < x.size(); ++i)
      if (core[i]) {
        lo = std::min(lo, x[i][k]);
        hi = std::max(hi, x[i][k]);
      }
    if (std::isfinite(a.min)) lo = a.min;
    if (std::isfinite(a.max)) hi = a.max;
    if (!(hi >= lo)) throw InputError(std::string("lut: empty range on axis ") + letters[k]);
    GridAxis g;
    g.name = letters[k];
    g.min = lo;
    if (hi - lo < kGridRangeTolerance * std::max(1.0, std::abs(lo))) {
      g.count = 1;
      g.step = a.step;
    } else {
      g.count = static_cast<int>(std::ceil((hi - lo) / a.step - 1e-9)) + 1;
      g.step = (hi - lo) / (g.count - 1);
    }
    axes.push_back(g);
  }
  return axes;
}

/// Median gap between the distinct sample coordinates along axis k.
double sample_spacing(const std::vector<std::array<double, 3>>& x, const std::vector<bool>& core, std::size_t k,
                      double step) {
  std::vector<double> v;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (core[i]) v.push_back(x[i][k]);
  std::sort(v.begin(), v.end());
  std::vector<double> gaps;
  double last = v.empty() ? 0.0 : v.front();
  for (double c : v)
    if (c - last > kSpacingMerge * step) {
      gaps.push_back(c - last);
      last = c;
    }
  if (gaps.empty()) return step;
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<long>(gaps.size() / 2), gaps.end());
  return gaps[gaps.size() / 2];
}

/**
 * Separable Gaussian smoothing of the grid, axis by axis: at each node a
 * Gaussian-weighted local polynomial fit along the axis (weights
 * e^{−j²/2σ²}, |j| ≤ 3σ) of degree `degree[k]`. Local-linear (degree 1): in
 * the interior, where the kernel is symmetric, exactly the Gaussian
 * convolution; near the edges the linear term removes the bias that a
 * truncated (renormalised) kernel gives to trends, so functions linear
 * along the axis pass unchanged. Local-quadratic (degree 2): quadratics
 * pass unchanged and a cubic keeps its slope, where the local-linear fit
 * shifts the value by ½·f''·σ² (Fan & Gijbels 1996, §3.2.1) — for the
 * temperature axis, whose smoothing spans several oven set points.
 */
void smooth_grid(RegularGrid& g, const std::vector<double>& sigma, const std::vector<int>& degree) {
  const std::size_t d = g.axes().size();
  const auto comps = static_cast<std::size_t>(g.components());
  for (std::size_t k = 0; k < d; ++k) {
    const GridAxis& ax = g.axes()[k];
    if (!(sigma[k] > 0.0) || ax.count < 2) continue;
    const double s_nodes = sigma[k] / ax.step;
    const long radius = static_cast<long>(std::ceil(kSmoothRadiusSigmas * s_nodes));
    const auto n = static_cast<long>(ax.count);
    // The equivalent kernel of node i: row 0 of (BᵀWB)⁻¹BᵀW over its window.
    std::vector<std::vector<double>> kernel(static_cast<std::size_t>(n));
    for (long i = 0; i < n; ++i) {
      const long lo = std::max(0L, i - radius), hi = std::min(n - 1, i + radius);
      const Eigen::Index m = std::min<Eigen::Index>(degree[k] + 1, hi - lo + 1);
      Eigen::MatrixXd b(hi - lo + 1, m);
      Eigen::VectorXd w(hi - lo + 1);
      for (long j = lo; j <= hi; ++j) {
        const double dj = static_cast<double>(j - i) / s_nodes;
        w[j - lo] = std::exp(-0.5 * dj * dj);
        for (Eigen::Index p = 0; p < m; ++p) b(j - lo, p) = std::pow(dj, static_cast<double>(p));
      }
      const Eigen::MatrixXd bw = b.transpose() * w.asDiagonal();
      const Eigen::VectorXd row = (bw * b).ldlt().solve(bw).row(0).transpose();
      kernel[static_cast<std::size_t>(i)].assign(row.data(), row.data() + row.size());
    }
    std::vector<double> line(static_cast<std::size_t>(n)), out(static_cast<std::size_t>(n));
    // Every line along axis k: the nodes whose index k is 0.
    for (std::size_t node = 0; node < g.nodes(); ++node) {
      const auto idx = g.node_indices(node);
      if (idx[k] != 0) continue;
      std::array<int, 3> cur = idx;
      for (std::size_t c = 0; c < comps; ++c) {
        for (long i = 0; i < n; ++i) {
          cur[k] = static_cast<int>(i);
          line[static_cast<std::size_t>(i)] = g.values[g.node_index(cur) * comps + c];
        }
        for (long i = 0; i < n; ++i) {
          const long lo = std::max(0L, i - radius);
          const std::vector<double>& kw = kernel[static_cast<std::size_t>(i)];
          double v = 0.0;
          for (std::size_t j = 0; j < kw.size(); ++j) v += kw[j] * line[static_cast<std::size_t>(lo) + j];
          out[static_cast<std::size_t>(i)] = v;
        }
        for (long i = 0; i < n; ++i) {
          cur[k] = static_cast<int>(i);
          g.values[g.node_index(cur) * comps + c] = out[static_cast<std::size_t>(i)];
        }
      }
    }
  }
}

/**
 * Regrids scattered samples (coordinates x, values v) onto a grid over the
 * core samples, fills uncovered nodes, smooths.
 */
RegularGrid make_table(const std::string& letters, const std::vector<std::array<double, 3>>& x,
                       const std::vector<std::vector<double>>& v, const std::vector<bool>& core, int comps,
                       const LutOptions& o) {
  RegularGrid g(make_axes(letters, x, core, o), comps);
  const std::size_t d = letters.size();
  const auto m = static_cast<Eigen::Index>(d + 1);
  std::array<double, 3> h{1.0, 1.0, 1.0};
  for (std::size_t k = 0; k < d; ++k) {
    const GridAxis& ax = g.axes()[k];
    h[k] = o.regrid_bandwidth * std::max(sample_spacing(x, core, k, ax.step), ax.step);
  }
  // Local-linear kernel regression at each node.
  Eigen::MatrixXd n(m, m), rhs(m, comps);
  Eigen::VectorXd basis(m);
  for (std::size_t node = 0; node < g.nodes(); ++node) {
    n.setZero();
    rhs.setZero();
    double wsum = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      double q = 0.0;
      bool inside = true;
      basis[0] = 1.0;
      for (std::size_t k = 0; k < d; ++k) {
        const double z = (x[i][k] - g.coordinate(node, static_cast<int>(k))) / h[k];
        if (std::abs(z) > kKernelCutoff) {
          inside = false;
          break;
        }
        q += z * z;
        basis[static_cast<Eigen::Index>(k + 1)] = z;
      }
      if (!inside) continue;
      const double w = std::exp(-0.5 * q);
      wsum += w;
      n.noalias() += w * basis * basis.transpose();
      for (int c = 0; c < comps; ++c) rhs.col(c) += w * v[i][static_cast<std::size_t>(c)] * basis;
    }
    if (!(wsum > 0.0)) {
      g.covered[node] = 0;
      continue;
    }
    for (Eigen::Index k = 1; k < m; ++k) n(k, k) += kRidge * wsum;
    const Eigen::MatrixXd sol = n.ldlt().solve(rhs);
    for (int c = 0; c < comps; ++c) g.values[node * static_cast<std::size_t>(comps) + static_cast<std::size_t>(c)] = sol(0, c);
  }
  // Fill the uncovered nodes from the nearest covered one (distance in bandwidths).
  std::vector<std::size_t> covered_nodes;
  for (std::size_t node = 0; node < g.nodes(); ++node)
    if (g.covered[node] != 0) covered_nodes.push_back(node);
  if (covered_nodes.empty()) throw InputError("lut: no grid node has samples within its kernel");
  for (std::size_t node = 0; node < g.nodes(); ++node) {
    if (g.covered[node] != 0) continue;
    double best = std::numeric_limits<double>::infinity();
    std::size_t src = covered_nodes.front();
    for (std::size_t c : covered_nodes) {
      double q = 0.0;
      for (std::size_t k = 0; k < d; ++k) {
        const double z = (g.coordinate(node, static_cast<int>(k)) - g.coordinate(c, static_cast<int>(k))) / h[k];
        q += z * z;
      }
      if (q < best) {
        best = q;
        src = c;
      }
    }
    for (int c = 0; c < comps; ++c)
      g.values[node * static_cast<std::size_t>(comps) + static_cast<std::size_t>(c)] =
          g.values[src * static_cast<std::size_t>(comps) + static_cast<std::size_t>(c)];
  }
  std::vector<double> sigma;
  std::vector<int> degree;
  for (char c : letters) {
    sigma.push_back(axis_options(o, c).smooth_sigma);
    degree.push_back(c == 'T' ? kTemperatureSmoothDegree : 1);
  }
  smooth_grid(g, sigma, degree);
  return g;
}

/// One averaged hold as the table sees it.
struct Sample {
  double temp, roll, pitch;  ///< coordinates: °C, rad, rad
  Eigen::Vector3d f, ef, ew; ///< measured f, its error, the gyro error
  bool core;                 ///< spans the grid (false for the deflection's level poses)
  int layer;                 ///< oven set point (temp_index)
  double time_s;             ///< mid-time of the hold
};

/// True when the hold lies within a grid step (or smoothing σ) of the level pose on every attitude axis.
bool near_level(const Sample& x, const std::string& letters, const LutOptions& o) {
  for (char c : letters) {
    const LutAxisOptions& a = axis_options(o, c);
    const double reach = std::max(a.step, a.smooth_sigma) * (1.0 + kSpacingMerge);  // a pose on the step counts
    if (c == 'R' && std::abs(x.roll) > reach) return false;
    if (c == 'P' && std::abs(x.pitch) > reach) return false;
    if (c == 'S' && std::abs(x.f.z() + o.gravity_mps2) > reach) return false;
  }
  return true;
}

/**
 * The table's temperature layers (lookup_table.hpp, LutThermalLayers): the
 * z table rebuilt from each set point's indicator (the same regrid, fill
 * and smoothing: the table is linear in its samples), read level at every
 * temperature node. Empty with fewer than two set points.
 */
LutThermalLayers thermal_layers(const std::vector<Sample>& s, const std::string& letters,
                                const std::vector<std::array<double, 3>>& x, const std::vector<bool>& core,
                                const LutOptions& o, double fit_rms_z_mps2) {
  LutThermalLayers out;
  std::map<int, std::size_t> column;
  for (const Sample& p : s) column.emplace(p.layer, 0);
  if (column.size() < 2 || letters.front() != 'T') return out;
  std::size_t next = 0;
  for (auto& [layer, c] : column) c = next++;
  const std::size_t nl = column.size();
  std::vector<double> temp_sum(nl, 0.0), time_sum(nl, 0.0);
  std::vector<int> count(nl, 0), near(nl, 0);
  std::vector<std::vector<double>> v(s.size(), std::vector<double>(nl, 0.0));
  for (std::size_t i = 0; i < s.size(); ++i) {
    const std::size_t j = column.at(s[i].layer);
    v[i][j] = 1.0;
    temp_sum[j] += s[i].temp;
    time_sum[j] += s[i].time_s;
    ++count[j];
    if (near_level(s[i], letters, o)) ++near[j];
  }
  for (std::size_t j = 0; j < nl; ++j) {
    out.temp_c.push_back(temp_sum[j] / count[j]);
    out.time_s.push_back(time_sum[j] / count[j]);
    out.white_sigma_mps2.push_back(fit_rms_z_mps2 / std::sqrt(static_cast<double>(std::max(near[j], 1))));
  }
  const RegularGrid g = make_table(letters, x, v, core, static_cast<int>(nl), o);
  const GridAxis& ta = g.axes().front();
  out.level_z_weights.resize(ta.count, static_cast<Eigen::Index>(nl));
  std::vector<double> row(nl);
  for (int n = 0; n < ta.count; ++n) {
    double q[3] = {0.0, 0.0, 0.0};
    for (std::size_t k = 0; k < letters.size(); ++k)
      q[k] = letters[k] == 'T' ? ta.min + n * ta.step : letters[k] == 'S' ? -o.gravity_mps2 : 0.0;
    (void)g.interpolate(q, row.data());
    out.node_temp_c.push_back(ta.min + n * ta.step);
    for (std::size_t j = 0; j < nl; ++j) out.level_z_weights(n, static_cast<Eigen::Index>(j)) = row[j];
  }
  return out;
}

}  // namespace

using detail::c_bn_of;

LookupTable build_lut(const std::vector<PoseAverage>& poses, const LutOptions& o) {
  if (!(std::isfinite(o.gravity_mps2) && o.gravity_mps2 > 0.0))
    throw InputError("lut: the local scalar gravity is required (lab.json site.gravity_mps2 or --gravity-mps2)");
  if (o.gyro && !std::isfinite(o.latitude_rad))
    throw InputError("lut: the gyro table needs the site latitude (lab.json site.lat_deg or --lat-deg)");
  if (poses.empty()) throw InputError("lut: no poses");
  LookupTable t;
  t.space = o.space;
  t.options = o;
  if (o.estimate_deflection) t.deflection = estimate_deflection(poses, o.gravity_mps2);
  const double xi = t.deflection.xi_rad, eta = t.deflection.eta_rad;
  const Eigen::Vector3d g_n = o.gravity_mps2 * Eigen::Vector3d(-xi, -eta, 1.0) / std::sqrt(1.0 + xi * xi + eta * eta);
  const Eigen::Vector3d w_n = std::isfinite(o.latitude_rad) ? earth::earth_rate_ned(o.latitude_rad) : Eigen::Vector3d::Zero();
  // Samples: errors (measured − true) and coordinates.
  std::vector<Sample> s;
  bool any_core = false;
  for (const PoseAverage& p : poses) {
    if (p.hold.pose.set == "settle") continue;
    if (!std::isfinite(p.avg.temp_mean_c))
      throw InputError("lut: hold " + std::to_string(p.hold.index) + " has no sensor temperature (imu.csv without temp_c)");
    const Eigen::Matrix3d c = c_bn_of(p.hold);
    Sample x;
    x.temp = p.avg.temp_mean_c;
    x.roll = p.hold.euler_rad[0];
    x.pitch = p.hold.euler_rad[1];
    x.f = p.avg.f_mps2;
    x.ef = p.avg.f_mps2 - c * (-g_n);
    x.ew = p.avg.omega_radps - c * w_n;
    x.core = p.hold.pose.set != "level";
    x.layer = p.hold.temp_index;
    x.time_s = 0.5 * (p.hold.t_start_s + p.hold.t_end_s);
    any_core = any_core || x.core;
    s.push_back(x);
  }
  if (s.empty()) throw InputError("lut: no pose holds to build the table from");
  if (!any_core)
    for (Sample& x : s) x.core = true;
  std::vector<bool> core;
  for (const Sample& x : s) core.push_back(x.core);
  auto coords = [&](const std::string& letters, int reading_axis) {
    std::vector<std::array<double, 3>> c(s.size());
    for (std::size_t i = 0; i < s.size(); ++i)
      for (std::size_t k = 0; k < letters.size(); ++k) {
        const char n = letters[k];
        c[i][k] = n == 'T' ? s[i].temp : n == 'R' ? s[i].roll : n == 'P' ? s[i].pitch : s[i].f[reading_axis];
      }
    return c;
  };
  const std::string accel_axes = sample_space_axes(o.space, true);
  const bool with_s = accel_axes.find('S') != std::string::npos;
  if (!with_s) {
    std::vector<std::vector<double>> v;
    for (const Sample& x : s) v.push_back({x.ef.x(), x.ef.y(), x.ef.z()});
    t.accel.push_back(make_table(accel_axes, coords(accel_axes, 0), v, core, 3, o));
  } else {
    for (int i = 0; i < 3; ++i) {
      std::vector<std::vector<double>> v;
      for (const Sample& x : s) v.push_back({x.ef[i]});
      t.accel.push_back(make_table(accel_axes, coords(accel_axes, i), v, core, 1, o));
    }
  }
  if (o.gyro) {
    const std::string gyro_axes = sample_space_axes(o.space, false);
    std::vector<std::vector<double>> v;
    for (const Sample& x : s) v.push_back({x.ew.x(), x.ew.y(), x.ew.z()});
    t.gyro.push_back(make_table(gyro_axes, coords(gyro_axes, 0), v, core, 3, o));
  }
  for (const GridAxis& a : t.accel.front().axes())
    if (a.name == 'T') {
      t.temp_min_c = a.min;
      t.temp_max_c = a.max();
    }
  // How well the table reproduces the core samples.
  Eigen::Vector3d ss = Eigen::Vector3d::Zero();
  int n = 0;
  for (const Sample& x : s) {
    if (!x.core) continue;
    Eigen::Vector3d e;
    (void)t.accel_error(x.temp, x.roll, x.pitch, x.f, e);
    ss += (e - x.ef).cwiseAbs2();
    ++n;
  }
  t.samples = n;
  t.fit_rms_mps2 = (ss / static_cast<double>(std::max(n, 1))).cwiseSqrt();
  t.layers = thermal_layers(s, accel_axes, coords(accel_axes, 2), core, o, t.fit_rms_mps2.z());
  return t;
}

}  // namespace strapgrav
