// Levelling of a campaign by its crossovers (see crossover_adjustment.hpp).
#include "engine/campaign/crossover_adjustment.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include "engine/core/error.hpp"

namespace strapgrav {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Robust spread of a normal sample from its median absolute value.
constexpr double kMadToSigma = 1.4826;
/// Seconds per hour (drifts are in mGal/h).
constexpr double kHour_s = 3600.0;

/// The units of the lines (in order of first appearance) and their mid-times.
void assign_units(const std::vector<SurveyLine>& lines, const AdjustmentOptions& o, AdjustmentResult& r) {
  std::map<std::pair<std::string, std::string>, std::size_t> index;
  std::vector<double> t_first, t_last;
  r.unit_of_line.resize(lines.size());
  for (std::size_t l = 0; l < lines.size(); ++l) {
    const SurveyLine& line = lines[l];
    const std::string id = o.unit == AdjustmentUnit::kLine ? line.line : std::string();
    auto [it, added] = index.emplace(std::make_pair(line.flight, id), r.units.size());
    if (added) {
      UnitCorrection u;
      u.flight = line.flight;
      u.line = id;
      r.units.push_back(u);
      t_first.push_back(std::numeric_limits<double>::infinity());
      t_last.push_back(-std::numeric_limits<double>::infinity());
    }
    const std::size_t k = it->second;
    r.unit_of_line[l] = k;
    for (const TrackPoint& p : line.points) {
      t_first[k] = std::min(t_first[k], p.time_s);
      t_last[k] = std::max(t_last[k], p.time_s);
    }
  }
  for (std::size_t k = 0; k < r.units.size(); ++k) r.units[k].t_mid_s = 0.5 * (t_first[k] + t_last[k]);
}

/// The unit that the datum names, or npos for the mean datum.
std::size_t datum_unit(const AdjustmentResult& r, const std::string& datum) {
  if (datum.empty() || datum == "mean") return std::string::npos;
  for (std::size_t k = 0; k < r.units.size(); ++k) {
    const UnitCorrection& u = r.units[k];
    const std::string name = u.line.empty() ? u.flight : u.flight + "/" + u.line;
    if (name == datum) return k;
  }
  throw InputError("datum", "'" + datum + "' is no " +
                                (r.options.unit == AdjustmentUnit::kLine ? "FLIGHT/LINE" : "FLIGHT") +
                                " of the campaign");
}

/// Union-find over the units.
struct Groups {
  std::vector<std::size_t> parent;
  explicit Groups(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t find(std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(std::size_t a, std::size_t b) { parent[find(a)] = find(b); }
};

/// One crossover as an observation of the units.
struct Observation {
  std::size_t ua, ub;  ///< units
  double tau_a_h, tau_b_h;  ///< times relative to the units' mid-times, h
  double y;            ///< diff, mGal
  double w;            ///< weight, 1/mGal²
};

std::vector<Observation> observations_of(const std::vector<Crossover>& xs, const AdjustmentResult& r,
                                         bool weighted) {
  // Crossovers without a usable σ get the median variance of the others.
  std::vector<double> var;
  for (const Crossover& x : xs) {
    const double v = x.a.sdgd_mgal * x.a.sdgd_mgal + x.b.sdgd_mgal * x.b.sdgd_mgal;
    if (std::isfinite(v) && v > 0.0) var.push_back(v);
  }
  double fallback = 1.0;
  if (!var.empty()) {
    std::nth_element(var.begin(), var.begin() + static_cast<std::ptrdiff_t>(var.size() / 2), var.end());
    fallback = var[var.size() / 2];
  }
  std::vector<Observation> obs;
  obs.reserve(xs.size());
  for (const Crossover& x : xs) {
    const std::size_t ua = r.unit_of_line[x.line_a], ub = r.unit_of_line[x.line_b];
    double v = x.a.sdgd_mgal * x.a.sdgd_mgal + x.b.sdgd_mgal * x.b.sdgd_mgal;
    if (!(std::isfinite(v) && v > 0.0)) v = fallback;
    obs.push_back({ua, ub, (x.a.time_s - r.units[ua].t_mid_s) / kHour_s,
                   (x.b.time_s - r.units[ub].t_mid_s) / kHour_s, x.diff_mgal(), weighted ? 1.0 / v : 1.0});
  }
  return obs;
}

/// Parameter layout of one solution: index of each unit's bias and drift (−1: fixed at 0).
struct Layout {
  std::vector<int> bias, drift;
  int size = 0;
  std::vector<std::vector<int>> mean_groups;  ///< bias indices of each group with the mean datum
};

Layout layout_of(const std::vector<Observation>& obs, const std::vector<bool>& rejected,
                 AdjustmentResult& r, std::size_t datum) {
  const std::size_t n = r.units.size();
  Groups groups(n);
  std::vector<double> t_min(n, std::numeric_limits<double>::infinity()), t_max(n, -t_min[0]);
  for (UnitCorrection& u : r.units) u.crossovers = 0;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (rejected[i]) continue;
    const Observation& o = obs[i];
    groups.join(o.ua, o.ub);
    for (auto [u, tau] : {std::pair{o.ua, o.tau_a_h}, std::pair{o.ub, o.tau_b_h}}) {
      ++r.units[u].crossovers;
      t_min[u] = std::min(t_min[u], tau);
      t_max[u] = std::max(t_max[u], tau);
    }
  }
  Layout lay;
  lay.bias.assign(n, -1);
  lay.drift.assign(n, -1);
  std::map<std::size_t, std::vector<int>> by_group;
  const std::size_t datum_group = datum == std::string::npos ? std::string::npos : groups.find(datum);
  for (std::size_t k = 0; k < n; ++k) {
    UnitCorrection& u = r.units[k];
    u.connected = u.crossovers > 0;
    u.drift_estimated = u.connected && r.options.model == AdjustmentModel::kBiasDrift &&
                        (t_max[k] - t_min[k]) * kHour_s >= r.options.min_drift_span_s;
    if (u.connected && k != datum) {
      lay.bias[k] = lay.size++;
      if (groups.find(k) != datum_group) by_group[groups.find(k)].push_back(lay.bias[k]);
    }
    if (u.drift_estimated) lay.drift[k] = lay.size++;
  }
  for (auto& [g, idx] : by_group) lay.mean_groups.push_back(std::move(idx));
  return lay;
}

/// Coefficients of one observation: (parameter index, coefficient), up to four.
int row_of(const Observation& o, const Layout& lay, int idx[4], double c[4]) {
  int m = 0;
  auto add = [&](int i, double v) {
    if (i >= 0) {
      idx[m] = i;
      c[m++] = v;
    }
  };
  add(lay.bias[o.ua], 1.0);
  add(lay.bias[o.ub], -1.0);
  add(lay.drift[o.ua], o.tau_a_h);
  add(lay.drift[o.ub], -o.tau_b_h);
  return m;
}

/// Solves one round: the parameters and, when asked, the datum-constrained inverse of N.
void solve(const std::vector<Observation>& obs, const std::vector<bool>& rejected, const Layout& lay,
           double drift_prior_mgal_per_h, Eigen::VectorXd& x, Eigen::MatrixXd* n_inv) {
  if (lay.size == 0) {
    // No kept crossover reaches any unit (lines that do not cross): nothing
    // to solve, and maxCoeff() of an empty diagonal below is undefined
    // (it crashed the campaign routes on such a campaign).
    x.resize(0);
    if (n_inv) n_inv->resize(0, 0);
    return;
  }
  Eigen::MatrixXd n = Eigen::MatrixXd::Zero(lay.size, lay.size);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(lay.size);
  int idx[4];
  double c[4];
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (rejected[i]) continue;
    const int m = row_of(obs[i], lay, idx, c);
    for (int a = 0; a < m; ++a) {
      rhs(idx[a]) += obs[i].w * c[a] * obs[i].y;
      for (int b = 0; b < m; ++b) n(idx[a], idx[b]) += obs[i].w * c[a] * c[b];
    }
  }
  if (drift_prior_mgal_per_h > 0.0)
    for (int d : lay.drift)
      if (d >= 0) n(d, d) += 1.0 / (drift_prior_mgal_per_h * drift_prior_mgal_per_h);
  // Mean datum: for the null vector ĉ of a group (its biases, unit norm),
  // (N + s ĉĉᵀ)⁻¹ = N⁺ + ĉĉᵀ/s and its solution has ĉᵀx = 0.
  const double s = std::max(n.diagonal().maxCoeff(), 1e-30);
  for (const std::vector<int>& g : lay.mean_groups) {
    const double cc = 1.0 / static_cast<double>(g.size());
    for (int a : g)
      for (int b : g) n(a, b) += s * cc;
  }
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(n);
  x = ldlt.solve(rhs);
  if (!n_inv) return;
  *n_inv = ldlt.solve(Eigen::MatrixXd::Identity(lay.size, lay.size));
  for (const std::vector<int>& g : lay.mean_groups) {
    const double cc = 1.0 / static_cast<double>(g.size());
    for (int a : g)
      for (int b : g) (*n_inv)(a, b) -= cc / s;
  }
}

double residual_of(const Observation& o, const Layout& lay, const Eigen::VectorXd& x) {
  int idx[4];
  double c[4];
  const int m = row_of(o, lay, idx, c);
  double pred = 0.0;
  for (int a = 0; a < m; ++a) pred += c[a] * x(idx[a]);
  return o.y - pred;
}

/// Rejects, among the kept observations beyond k robust σ, those that are
/// the worst of both their units; true when any was. An outlier drags its
/// units' corrections, so the other crossovers of those units look bad
/// until it is gone: one rejection per unit and round keeps them, while
/// outliers of unrelated units go in the same round.
bool reject_outliers(const std::vector<Observation>& obs, const Layout& lay, const Eigen::VectorXd& x,
                     std::size_t n_units, double k, std::vector<bool>& rejected) {
  if (k <= 0.0) return false;
  std::vector<double> r(obs.size(), 0.0), kept;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (rejected[i]) continue;
    r[i] = std::abs(residual_of(obs[i], lay, x)) * std::sqrt(obs[i].w);
    kept.push_back(r[i]);
  }
  if (kept.size() < 3) return false;
  std::nth_element(kept.begin(), kept.begin() + static_cast<std::ptrdiff_t>(kept.size() / 2), kept.end());
  const double limit = k * kMadToSigma * kept[kept.size() / 2];
  if (!(limit > 0.0)) return false;
  // The worst candidate of each unit.
  std::vector<std::size_t> worst(n_units, obs.size());
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (rejected[i] || r[i] <= limit) continue;
    for (std::size_t u : {obs[i].ua, obs[i].ub})
      if (worst[u] == obs.size() || r[i] > r[worst[u]]) worst[u] = i;
  }
  bool any = false;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (rejected[i] || r[i] <= limit || worst[obs[i].ua] != i || worst[obs[i].ub] != i) continue;
    rejected[i] = true;
    any = true;
  }
  return any;
}

/// Stores the solution in the units, the adjusted differences and the statistics.
void finish(const std::vector<Crossover>& xs, const std::vector<Observation>& obs, const Layout& lay,
            const Eigen::VectorXd& x, const Eigen::MatrixXd& n_inv, AdjustmentResult& r) {
  double vwv = 0.0;
  r.used = 0;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (r.rejected[i]) continue;
    const double v = residual_of(obs[i], lay, x);
    vwv += obs[i].w * v * v;
    ++r.used;
  }
  const long dof = static_cast<long>(r.used) - lay.size + static_cast<long>(lay.mean_groups.size());
  r.sigma0 = dof > 0 ? std::sqrt(vwv / static_cast<double>(dof)) : 1.0;
  for (std::size_t k = 0; k < r.units.size(); ++k) {
    UnitCorrection& u = r.units[k];
    const int b = lay.bias[k], d = lay.drift[k];
    u.bias_mgal = b >= 0 ? x(b) : 0.0;
    u.drift_mgal_per_h = d >= 0 ? x(d) : 0.0;
    u.sigma_mgal = b >= 0 ? r.sigma0 * std::sqrt(std::max(n_inv(b, b), 0.0)) : (u.connected ? 0.0 : kNaN);
    u.sigma_drift_mgal_per_h = d >= 0 ? r.sigma0 * std::sqrt(std::max(n_inv(d, d), 0.0)) : kNaN;
  }
  std::vector<double> before, after;
  r.diff_adjusted_mgal.resize(xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const UnitCorrection& ua = r.units[obs[i].ua];
    const UnitCorrection& ub = r.units[obs[i].ub];
    r.diff_adjusted_mgal[i] = xs[i].diff_mgal() - (ua.at(xs[i].a.time_s) - ub.at(xs[i].b.time_s));
    if (r.rejected[i]) continue;
    before.push_back(xs[i].diff_mgal());
    after.push_back(r.diff_adjusted_mgal[i]);
  }
  r.rms_before_mgal = rms_of(before);
  r.rms_after_mgal = rms_of(after);
}

}  // namespace

double rms_of(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

AdjustmentResult adjust_crossovers(const std::vector<SurveyLine>& lines, const std::vector<Crossover>& crossovers,
                                   const AdjustmentOptions& options) {
  AdjustmentResult r;
  r.options = options;
  assign_units(lines, options, r);
  const std::size_t datum = datum_unit(r, options.datum);
  const std::vector<Observation> obs = observations_of(crossovers, r, options.weighted);
  r.rejected.assign(crossovers.size(), false);
  Layout lay;
  Eigen::VectorXd x;
  Eigen::MatrixXd n_inv;
  // Solve, reject, solve again until no crossover is rejected (or the
  // rounds run out: then the last solution stands with its kept set).
  for (r.iterations = 1;; ++r.iterations) {
    lay = layout_of(obs, r.rejected, r, datum);
    solve(obs, r.rejected, lay, options.drift_prior_mgal_per_h, x, nullptr);
    if (r.iterations >= options.max_iterations ||
        !reject_outliers(obs, lay, x, r.units.size(), options.reject_k, r.rejected))
      break;
  }
  solve(obs, r.rejected, lay, options.drift_prior_mgal_per_h, x, &n_inv);
  finish(crossovers, obs, lay, x, n_inv, r);
  return r;
}

}  // namespace strapgrav
