// Building the look-up table: sample errors, regridding, smoothing (see lut_build.hpp).
#include "engine/calibration/lut_build.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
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
 * Gaussian-weighted local-linear fit along the axis (weights e^{−j²/2σ²},
 * |j| ≤ 3σ). In the interior, where the kernel is symmetric, this is
 * exactly the Gaussian convolution; near the edges the linear term removes
 * the bias that a truncated (renormalised) kernel gives to trends, so
 * functions linear along the axis pass unchanged.
 */
void smooth_grid(RegularGrid& g, const std::vector<double>& sigma) {
  const std::size_t d = g.axes().size();
  const auto comps = static_cast<std::size_t>(g.components());
  for (std::size_t k = 0; k < d; ++k) {
    const GridAxis& ax = g.axes()[k];
    if (!(sigma[k] > 0.0) || ax.count < 2) continue;
    const double s_nodes = sigma[k] / ax.step;
    const long radius = static_cast<long>(std::ceil(kSmoothRadiusSigmas * s_nodes));
    const auto n = static_cast<long>(ax.count);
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
          double s0 = 0.0, s1 = 0.0, s2 = 0.0, t0 = 0.0, t1 = 0.0;
          for (long j = std::max(0L, i - radius); j <= std::min(n - 1, i + radius); ++j) {
            const double dj = static_cast<double>(j - i);
            const double w = std::exp(-0.5 * dj * dj / (s_nodes * s_nodes));
            const double f = line[static_cast<std::size_t>(j)];
            s0 += w;
            s1 += w * dj;
            s2 += w * dj * dj;
            t0 += w * f;
            t1 += w * dj * f;
          }
          const double det = s0 * s2 - s1 * s1;
          out[static_cast<std::size_t>(i)] = det > 1e-12 * s0 * s2 ? (s2 * t0 - s1 * t1) / det : t0 / s0;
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
  for (char c : letters) sigma.push_back(axis_options(o, c).smooth_sigma);
  smooth_grid(g, sigma);
  return g;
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
  struct Sample {
    double temp, roll, pitch;
    Eigen::Vector3d f, ef, ew;
    bool core;
  };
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
  return t;
}

}  // namespace strapgrav
