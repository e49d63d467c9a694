// Sample-based (look-up table) calibration (see calibration_lut.hpp).
#include "engine/calibration/calibration_lut.hpp"
#include "engine/core/units.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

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
/// RegularGrid::interpolate bit of an uncovered corner.
constexpr unsigned kGridUncoveredBit = 1u << 7;
/// Smallest accepted σ of an average in the deflection adjustment, m/s².
constexpr double kMinSigma_mps2 = 1e-10;
/// Tolerance of axis ranges.
constexpr double kRangeTolerance = 1e-9;

/// JSON unit of an axis coordinate: degrees for R and P.
double axis_json_factor(char name) { return (name == 'R' || name == 'P') ? 1.0 / kDeg_rad : 1.0; }

unsigned axis_flag(char name) {
  switch (name) {
    case 'T': return kCorrectionTemperatureClamped;
    case 'R':
    case 'P': return kCorrectionAttitudeClamped;
    default: return kCorrectionReadingClamped;
  }
}

/// Flags of RegularGrid::interpolate mapped onto CorrectionFlag bits.
unsigned map_flags(unsigned bits, const RegularGrid& g) {
  if (bits == 0) return 0;
  unsigned f = (bits & kGridUncoveredBit) != 0 ? kCorrectionUncovered : 0u;
  for (std::size_t k = 0; k < g.axes().size(); ++k)
    if ((bits & (1u << k)) != 0) f |= axis_flag(g.axes()[k].name);
  return f;
}

Eigen::Matrix3d c_bn_of(const LabHold& h) {
  return earth::euler_to_quaternion(h.euler_rad[0], h.euler_rad[1], h.euler_rad[2]).toRotationMatrix().transpose();
}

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
    if (hi - lo < kRangeTolerance * std::max(1.0, std::abs(lo))) {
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

nlohmann::json grid_json(const RegularGrid& g, double value_factor, const std::string& unit) {
  nlohmann::json axes = nlohmann::json::array();
  for (const GridAxis& a : g.axes()) {
    const double f = axis_json_factor(a.name);
    axes.push_back({{"name", std::string(1, a.name)}, {"min", a.min * f}, {"step", a.step * f}, {"count", a.count}});
  }
  nlohmann::json vals = nlohmann::json::array();
  for (double x : g.values) vals.push_back(x * value_factor);
  nlohmann::json cov = nlohmann::json::array();
  for (std::uint8_t c : g.covered) cov.push_back(static_cast<int>(c));
  return {{"axes", axes}, {"components", g.components()}, {"unit", unit}, {"values", vals}, {"covered", cov}};
}

RegularGrid grid_from_json(JsonObject& o, double value_factor, const std::string& unit) {
  std::vector<GridAxis> axes;
  for (JsonObject& a : o.objects("axes")) {
    GridAxis g;
    const std::string name = a.string_or("name", "T", {"T", "R", "P", "S"});
    g.name = name[0];
    const double f = axis_json_factor(g.name);
    g.min = a.number("min") / f;
    g.step = a.number("step", 1e-12) / f;
    g.count = static_cast<int>(a.integer("count", 1, 100000));
    a.finish();
    axes.push_back(g);
  }
  const int comps = static_cast<int>(o.integer("components", 1, 3));
  (void)o.string_or("unit", unit, {unit});
  RegularGrid g(axes, comps);
  const std::vector<double> vals = o.number_list("values");
  if (vals.size() != g.nodes() * static_cast<std::size_t>(comps))
    o.fail("values", "expected nodes x components = " + std::to_string(g.nodes() * static_cast<std::size_t>(comps)) + " numbers");
  for (std::size_t i = 0; i < vals.size(); ++i) g.values[i] = vals[i] / value_factor;
  const std::vector<double> cov = o.number_list("covered");
  if (cov.size() != g.nodes()) o.fail("covered", "expected one 0/1 per node (" + std::to_string(g.nodes()) + ")");
  for (std::size_t i = 0; i < cov.size(); ++i) g.covered[i] = cov[i] != 0.0 ? 1 : 0;
  o.finish();
  return g;
}

nlohmann::json num_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

double number_or_null(JsonObject& o, const std::string& key) {
  const nlohmann::json* v = o.raw(key);
  if (v == nullptr || v->is_null()) return kNaN;
  if (!v->is_number()) o.fail(key, "expected a number or null");
  return v->get<double>();
}

}  // namespace

// ----------------------------------------------------------------------------

std::string to_string(SampleSpace s) {
  switch (s) {
    case SampleSpace::T: return "T";
    case SampleSpace::TS: return "TS";
    case SampleSpace::TRP: return "TRP";
    case SampleSpace::TPS: return "TPS";
    case SampleSpace::TRS: return "TRS";
  }
  return "TRP";
}

SampleSpace sample_space_from_string(const std::string& s) {
  for (SampleSpace x : {SampleSpace::T, SampleSpace::TS, SampleSpace::TRP, SampleSpace::TPS, SampleSpace::TRS})
    if (to_string(x) == s) return x;
  throw InputError("lut: unknown sample space \"" + s + "\" (known: T, TS, TRP, TPS, TRS)");
}

std::string sample_space_axes(SampleSpace s, bool with_reading) {
  std::string a = to_string(s);
  if (!with_reading) a.erase(std::remove(a.begin(), a.end(), 'S'), a.end());
  return a;
}

// ----------------------------------------------------------------------------

RegularGrid::RegularGrid(std::vector<GridAxis> axes, int components) : axes_(std::move(axes)), comps_(components) {
  if (axes_.empty() || axes_.size() > 3) throw InputError("lut grid: 1 to 3 axes");
  if (comps_ < 1) throw InputError("lut grid: at least one component");
  nodes_ = 1;
  for (std::size_t k = 0; k < axes_.size(); ++k) {
    if (axes_[k].count < 1) throw InputError("lut grid: axis count must be >= 1");
    if (!(axes_[k].step > 0.0)) throw InputError("lut grid: axis step must be > 0");
    stride_[k] = nodes_;
    nodes_ *= static_cast<std::size_t>(axes_[k].count);
  }
  values.assign(nodes_ * static_cast<std::size_t>(comps_), 0.0);
  covered.assign(nodes_, 1);
}

std::size_t RegularGrid::node_index(const std::array<int, 3>& idx) const {
  std::size_t n = 0;
  for (std::size_t k = 0; k < axes_.size(); ++k) n += static_cast<std::size_t>(idx[k]) * stride_[k];
  return n;
}

std::array<int, 3> RegularGrid::node_indices(std::size_t node) const {
  std::array<int, 3> idx{0, 0, 0};
  for (std::size_t k = 0; k < axes_.size(); ++k) {
    idx[k] = static_cast<int>(node % static_cast<std::size_t>(axes_[k].count));
    node /= static_cast<std::size_t>(axes_[k].count);
  }
  return idx;
}

double RegularGrid::coordinate(std::size_t node, int k) const {
  const auto idx = node_indices(node);
  const GridAxis& a = axes_[static_cast<std::size_t>(k)];
  return a.min + a.step * idx[static_cast<std::size_t>(k)];
}

unsigned RegularGrid::interpolate(const double* x, double* out) const {
  if (axes_.size() == 3 && comps_ == 3) return interpolate3(x, out);
  unsigned flags = 0;
  std::size_t base = 0;
  double w[3] = {0.0, 0.0, 0.0};
  std::size_t st[3] = {0, 0, 0};
  const std::size_t d = axes_.size();
  for (std::size_t k = 0; k < d; ++k) {
    const GridAxis& a = axes_[k];
    const double last = static_cast<double>(a.count - 1);
    double u = (x[k] - a.min) / a.step;
    if (!(u >= 0.0)) {  // below, or NaN
      if (!(u >= -kRangeTolerance)) flags |= 1u << k;
      u = 0.0;
    } else if (u > last) {
      if (u > last + kRangeTolerance) flags |= 1u << k;
      u = last;
    }
    if (a.count == 1) continue;
    auto i = static_cast<std::size_t>(u);
    if (i >= static_cast<std::size_t>(a.count - 1)) i = static_cast<std::size_t>(a.count - 2);
    w[k] = u - static_cast<double>(i);
    st[k] = stride_[k];
    base += i * stride_[k];
  }
  const auto comps = static_cast<std::size_t>(comps_);
  for (std::size_t c = 0; c < comps; ++c) out[c] = 0.0;
  const unsigned corners = 1u << d;
  for (unsigned corner = 0; corner < corners; ++corner) {
    double wt = 1.0;
    std::size_t idx = base;
    for (std::size_t k = 0; k < d; ++k) {
      if ((corner >> k) & 1u) {
        wt *= w[k];
        idx += st[k];
      } else {
        wt *= 1.0 - w[k];
      }
    }
    if (wt == 0.0) continue;
    if (covered[idx] == 0) flags |= kGridUncoveredBit;
    const double* v = &values[idx * comps];
    for (std::size_t c = 0; c < comps; ++c) out[c] += wt * v[c];
  }
  return flags;
}

unsigned RegularGrid::interpolate3(const double* x, double* out) const {
  // The TRP case (3 axes, 3 components) unrolled: what processing calls per sample.
  unsigned flags = 0;
  std::size_t base = 0;
  double w[3];
  std::size_t st[3];
  for (std::size_t k = 0; k < 3; ++k) {
    const GridAxis& a = axes_[k];
    const double last = static_cast<double>(a.count - 1);
    double u = (x[k] - a.min) / a.step;
    if (!(u >= 0.0)) {
      if (!(u >= -kRangeTolerance)) flags |= 1u << k;
      u = 0.0;
    } else if (u > last) {
      if (u > last + kRangeTolerance) flags |= 1u << k;
      u = last;
    }
    if (a.count == 1) {
      w[k] = 0.0;
      st[k] = 0;
      continue;
    }
    auto i = static_cast<std::size_t>(u);
    if (i >= static_cast<std::size_t>(a.count - 1)) i = static_cast<std::size_t>(a.count - 2);
    w[k] = u - static_cast<double>(i);
    st[k] = stride_[k];
    base += i * stride_[k];
  }
  const double w0[2] = {1.0 - w[0], w[0]}, w1[2] = {1.0 - w[1], w[1]}, w2[2] = {1.0 - w[2], w[2]};
  double o0 = 0.0, o1 = 0.0, o2 = 0.0;
  for (int c2 = 0; c2 < 2; ++c2)
    for (int c1 = 0; c1 < 2; ++c1)
      for (int c0 = 0; c0 < 2; ++c0) {
        const std::size_t idx = base + (c0 != 0 ? st[0] : 0) + (c1 != 0 ? st[1] : 0) + (c2 != 0 ? st[2] : 0);
        const double wt = w0[c0] * w1[c1] * w2[c2];
        const double* v = &values[idx * 3];
        o0 += wt * v[0];
        o1 += wt * v[1];
        o2 += wt * v[2];
        if (covered[idx] == 0 && wt != 0.0) flags |= kGridUncoveredBit;
      }
  out[0] = o0;
  out[1] = o1;
  out[2] = o2;
  return flags;
}

// ----------------------------------------------------------------------------

std::vector<PoseAverage> average_holds(const StaticIntervalDetector& det, const std::vector<LabHold>& holds,
                                       double guard_s) {
  std::vector<PoseAverage> out;
  for (const LabHold& h : holds) {
    if (h.pose.set == "settle") continue;
    PoseAverage p;
    p.hold = h;
    p.avg = det.average_window(h.t_start_s + guard_s, h.t_end_s - guard_s);
    if (p.avg.samples == 0) {
      std::ostringstream m;
      m.precision(12);
      m << "lut: hold " << h.index << " (" << h.pose.label << ", t = " << h.t_start_s << " … " << h.t_end_s
        << ") has no IMU data inside its window: does imu.csv belong to this poses.csv?";
      throw InputError(m.str());
    }
    out.push_back(p);
  }
  return out;
}

DeflectionEstimate estimate_deflection(const std::vector<PoseAverage>& poses, double g) {
  std::vector<const PoseAverage*> level;
  for (const PoseAverage& p : poses)
    if (p.hold.pose.set == "level") level.push_back(&p);
  if (level.size() < 2)
    throw InputError("lut: the deflection adjustment needs the horizontal poses (pose set \"level\": upright, "
                     "turned by 180°, upside down) at each temperature; found " + std::to_string(level.size()));
  // Bias groups: temperature index and repetition.
  std::map<std::pair<int, int>, int> group_of;
  for (const PoseAverage* p : level) group_of.emplace(std::make_pair(p->hold.temp_index, p->hold.repetition), 0);
  int next = 0;
  for (auto& kv : group_of) kv.second = next++;
  std::vector<bool> up(static_cast<std::size_t>(next), false), down(static_cast<std::size_t>(next), false);
  for (const PoseAverage* p : level) {
    const auto gi = static_cast<std::size_t>(group_of[{p->hold.temp_index, p->hold.repetition}]);
    (p->avg.f_mps2.z() < 0.0 ? up : down)[gi] = true;
  }
  // Unknowns: ξ, η, then per group b_x, b_y [, c_x, c_y].
  std::vector<int> first(static_cast<std::size_t>(next));
  int u = 2;
  for (int gi = 0; gi < next; ++gi) {
    first[static_cast<std::size_t>(gi)] = u;
    u += (up[static_cast<std::size_t>(gi)] && down[static_cast<std::size_t>(gi)]) ? 4 : 2;
  }
  const auto rows = static_cast<Eigen::Index>(2 * level.size());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(rows, u);
  Eigen::VectorXd l(rows), w(rows);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(u);
  for (int it = 0; it < 3; ++it) {
    const double nrm = std::sqrt(1.0 + x[0] * x[0] + x[1] * x[1]);
    a.setZero();
    for (std::size_t p = 0; p < level.size(); ++p) {
      const PoseAverage& pa = *level[p];
      const Eigen::Matrix3d c = c_bn_of(pa.hold);
      const auto gi = static_cast<std::size_t>(group_of[{pa.hold.temp_index, pa.hold.repetition}]);
      const bool both = up[gi] && down[gi];
      const double sgn = pa.avg.f_mps2.z() < 0.0 ? 1.0 : -1.0;
      const Eigen::Vector3d sig = pa.avg.f_sigma_mps2();
      for (int h = 0; h < 2; ++h) {
        const auto r = static_cast<Eigen::Index>(2 * p + static_cast<std::size_t>(h));
        a(r, 0) = c(h, 0) * g / nrm;
        a(r, 1) = c(h, 1) * g / nrm;
        a(r, first[gi] + h) = 1.0;
        if (both) a(r, first[gi] + 2 + h) = sgn;
        l[r] = pa.avg.f_mps2[h] + c(h, 2) * g / nrm;
        const double s = std::isfinite(sig[h]) ? std::max(sig[h], kMinSigma_mps2) : kMicroG_mps2;
        w[r] = 1.0 / (s * s);
      }
    }
    const Eigen::VectorXd sw = w.cwiseSqrt();
    const Eigen::MatrixXd aw = sw.asDiagonal() * a;
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(aw);
    if (qr.rank() < u)
      throw InputError("lut: the horizontal poses do not separate the deflection of the vertical from the "
                       "sensor biases: each temperature needs the level poses turned by 180° (pose set \"level\")");
    x = qr.solve(sw.asDiagonal() * l);
  }
  const Eigen::VectorXd res = a * x - l;
  const double red = static_cast<double>(rows - u);
  const double s0sq = red > 0 ? res.dot(w.asDiagonal() * res) / red : 1.0;
  const Eigen::MatrixXd cov = s0sq * (a.transpose() * w.asDiagonal() * a).inverse();
  DeflectionEstimate d;
  d.estimated = true;
  d.xi_rad = x[0];
  d.eta_rad = x[1];
  d.sigma_xi_rad = std::sqrt(cov(0, 0));
  d.sigma_eta_rad = std::sqrt(cov(1, 1));
  d.level_poses = static_cast<int>(level.size());
  d.groups = next;
  d.rms_residual_mps2 = std::sqrt(res.squaredNorm() / static_cast<double>(rows));
  return d;
}

// ----------------------------------------------------------------------------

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

// ----------------------------------------------------------------------------

unsigned LookupTable::accel_error(double temp_c, double roll_rad, double pitch_rad, const Eigen::Vector3d& f,
                                  Eigen::Vector3d& e) const {
  unsigned flags = 0;
  double temp = temp_c;
  if (!std::isfinite(temp)) {
    temp = 0.5 * (temp_min_c + temp_max_c);
    flags |= kCorrectionNoTemperature;
  }
  double x[3];
  for (std::size_t gi = 0; gi < accel.size(); ++gi) {
    const RegularGrid& g = accel[gi];
    for (std::size_t k = 0; k < g.axes().size(); ++k) {
      const char n = g.axes()[k].name;
      x[k] = n == 'T' ? temp : n == 'R' ? roll_rad : n == 'P' ? pitch_rad : f[static_cast<Eigen::Index>(gi)];
    }
    if (g.components() == 3) {
      flags |= map_flags(g.interpolate(x, e.data()), g);
    } else {
      double v = 0.0;
      flags |= map_flags(g.interpolate(x, &v), g);
      e[static_cast<Eigen::Index>(gi)] = v;
    }
  }
  return flags;
}

unsigned LookupTable::gyro_error(double temp_c, double roll_rad, double pitch_rad, Eigen::Vector3d& e) const {
  e.setZero();
  if (gyro.empty()) return 0;
  unsigned flags = 0;
  double temp = temp_c;
  if (!std::isfinite(temp)) {
    temp = 0.5 * (temp_min_c + temp_max_c);
    flags |= kCorrectionNoTemperature;
  }
  const RegularGrid& g = gyro.front();
  double x[3];
  for (std::size_t k = 0; k < g.axes().size(); ++k) {
    const char n = g.axes()[k].name;
    x[k] = n == 'T' ? temp : n == 'R' ? roll_rad : pitch_rad;
  }
  return flags | map_flags(g.interpolate(x, e.data()), g);
}

unsigned LookupTable::correct(ImuSample& s, double roll_rad, double pitch_rad, double dt_s) const {
  Eigen::Vector3d e;
  unsigned flags = accel_error(s.temp_c, roll_rad, pitch_rad, s.dv_mps / dt_s, e);
  s.dv_mps -= e * dt_s;
  if (!gyro.empty()) {
    Eigen::Vector3d ew;
    flags |= gyro_error(s.temp_c, roll_rad, pitch_rad, ew);
    s.dtheta_rad -= ew * dt_s;
  }
  return flags;
}

// ----------------------------------------------------------------------------

nlohmann::json to_json(const LookupTable& t) {
  const LutOptions& o = t.options;
  nlohmann::json accel = nlohmann::json::array(), gyro = nlohmann::json::array();
  for (const RegularGrid& g : t.accel) accel.push_back(grid_json(g, 1.0 / kMicroG_mps2, "ug"));
  for (const RegularGrid& g : t.gyro) gyro.push_back(grid_json(g, 1.0 / kDegPerHour_radps, "deg_per_h"));
  const DeflectionEstimate& d = t.deflection;
  auto axis_opt = [](const LutAxisOptions& a, double f) {
    return nlohmann::json{{"step", a.step * f}, {"min", num_or_null(a.min * f)}, {"max", num_or_null(a.max * f)},
                          {"smooth_sigma", a.smooth_sigma * f}};
  };
  return {{"space", to_string(t.space)},
          {"outside_policy", "clamp-to-edge-and-flag"},
          {"temp_min_c", num_or_null(t.temp_min_c)},
          {"temp_max_c", num_or_null(t.temp_max_c)},
          {"samples", t.samples},
          {"fit_rms_ug",
           {num_or_null(t.fit_rms_mps2.x() / kMicroG_mps2), num_or_null(t.fit_rms_mps2.y() / kMicroG_mps2),
            num_or_null(t.fit_rms_mps2.z() / kMicroG_mps2)}},
          {"deflection",
           {{"estimated", d.estimated},
            {"xi_arcsec", d.xi_rad / kArcsec_rad},
            {"eta_arcsec", d.eta_rad / kArcsec_rad},
            {"sigma_xi_arcsec", num_or_null(d.sigma_xi_rad / kArcsec_rad)},
            {"sigma_eta_arcsec", num_or_null(d.sigma_eta_rad / kArcsec_rad)},
            {"level_poses", d.level_poses},
            {"groups", d.groups},
            {"rms_residual_ug", num_or_null(d.rms_residual_mps2 / kMicroG_mps2)}}},
          {"options",
           {{"T_c", axis_opt(o.t, 1.0)},
            {"R_deg", axis_opt(o.r, 1.0 / kDeg_rad)},
            {"P_deg", axis_opt(o.p, 1.0 / kDeg_rad)},
            {"S_mps2", axis_opt(o.s, 1.0)},
            {"gyro", o.gyro},
            {"estimate_deflection", o.estimate_deflection},
            {"gravity_mps2", num_or_null(o.gravity_mps2)},
            {"lat_deg", num_or_null(o.latitude_rad / kDeg_rad)},
            {"guard_s", o.guard_s},
            {"regrid_bandwidth", o.regrid_bandwidth}}},
          {"accel", accel},
          {"gyro", gyro}};
}

LookupTable lookup_table_from_json(JsonObject& o) {
  LookupTable t;
  t.space = sample_space_from_string(o.string("space"));
  (void)o.string_or("outside_policy", "clamp-to-edge-and-flag", {"clamp-to-edge-and-flag"});
  t.temp_min_c = number_or_null(o, "temp_min_c");
  t.temp_max_c = number_or_null(o, "temp_max_c");
  t.samples = static_cast<int>(o.integer_or("samples", 0, 0));
  if (const nlohmann::json* f = o.raw("fit_rms_ug"))
    if (f->is_array() && f->size() == 3)
      for (std::size_t i = 0; i < 3; ++i)
        t.fit_rms_mps2[static_cast<Eigen::Index>(i)] = (*f)[i].is_number() ? (*f)[i].get<double>() * kMicroG_mps2 : kNaN;
  {
    JsonObject d = o.object("deflection");
    t.deflection.estimated = d.boolean_or("estimated", false);
    t.deflection.xi_rad = d.number("xi_arcsec") * kArcsec_rad;
    t.deflection.eta_rad = d.number("eta_arcsec") * kArcsec_rad;
    t.deflection.sigma_xi_rad = number_or_null(d, "sigma_xi_arcsec") * kArcsec_rad;
    t.deflection.sigma_eta_rad = number_or_null(d, "sigma_eta_arcsec") * kArcsec_rad;
    t.deflection.level_poses = static_cast<int>(d.integer_or("level_poses", 0, 0));
    t.deflection.groups = static_cast<int>(d.integer_or("groups", 0, 0));
    t.deflection.rms_residual_mps2 = number_or_null(d, "rms_residual_ug") * kMicroG_mps2;
    d.finish();
  }
  if (o.has("options")) {
    JsonObject p = o.object("options");
    auto axis_opt = [&](const std::string& key, LutAxisOptions& a, double f) {
      if (!p.has(key)) return;
      JsonObject x = p.object(key);
      a.step = x.number("step", 0.0) / f;
      a.min = number_or_null(x, "min") / f;
      a.max = number_or_null(x, "max") / f;
      a.smooth_sigma = x.number("smooth_sigma", 0.0) / f;
      x.finish();
    };
    axis_opt("T_c", t.options.t, 1.0);
    axis_opt("R_deg", t.options.r, 1.0 / kDeg_rad);
    axis_opt("P_deg", t.options.p, 1.0 / kDeg_rad);
    axis_opt("S_mps2", t.options.s, 1.0);
    t.options.gyro = p.boolean_or("gyro", false);
    t.options.estimate_deflection = p.boolean_or("estimate_deflection", true);
    t.options.gravity_mps2 = number_or_null(p, "gravity_mps2");
    t.options.latitude_rad = number_or_null(p, "lat_deg") * kDeg_rad;
    t.options.guard_s = p.number_or("guard_s", t.options.guard_s, 0.0);
    t.options.regrid_bandwidth = p.number_or("regrid_bandwidth", t.options.regrid_bandwidth, 0.0);
    p.finish();
  }
  t.options.space = t.space;
  for (JsonObject& g : o.objects("accel")) t.accel.push_back(grid_from_json(g, 1.0 / kMicroG_mps2, "ug"));
  if (o.has("gyro"))
    for (JsonObject& g : o.objects("gyro")) t.gyro.push_back(grid_from_json(g, 1.0 / kDegPerHour_radps, "deg_per_h"));
  const std::string expect = sample_space_axes(t.space, true);
  const bool with_s = expect.find('S') != std::string::npos;
  if (t.accel.size() != (with_s ? 3u : 1u))
    o.fail("accel", std::string("space ") + to_string(t.space) + " needs " + (with_s ? "3 grids (one per axis)" : "1 grid"));
  for (const RegularGrid& g : t.accel) {
    std::string names;
    for (const GridAxis& a : g.axes()) names += a.name;
    if (names != expect) o.fail("accel", "grid axes " + names + " do not match the space " + expect);
    if (g.components() != (with_s ? 1 : 3)) o.fail("accel", "wrong number of components");
  }
  for (const RegularGrid& g : t.gyro) {
    std::string names;
    for (const GridAxis& a : g.axes()) names += a.name;
    if (names != sample_space_axes(t.space, false) || g.components() != 3)
      o.fail("gyro", "grid axes " + names + " do not match the space " + sample_space_axes(t.space, false));
  }
  o.finish();
  return t;
}

}  // namespace strapgrav
