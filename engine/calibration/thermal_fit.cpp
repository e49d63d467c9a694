// Thermal calibration fits: per-temperature BSC/BSSC polynomials and the 1-D
// Z-bias approach (see thermal_fit.hpp).
#include "engine/calibration/thermal_fit.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <sstream>
#include <string>

#include "engine/calibration/detail/adjustment.hpp"
#include "engine/calibration/polynomial_fit.hpp"
#include "engine/core/error.hpp"

namespace strapgrav {

namespace {

/// Temperatures closer than this count as one for the degree of the 1-D fit, °C.
constexpr double kDistinctTemperature_c = 0.05;

using detail::kGyroSignificance;

/// The intervals whose sensor temperature is settled (spans at most
/// max_interval_span_c); notes how many were skipped.
/// @throws InputError when none is left
std::vector<StaticAverage> settled_intervals(const std::vector<StaticAverage>& all, const ThermalOptions& o,
                                             const std::string& method, ThermalCalibration& t) {
  std::vector<StaticAverage> iv;
  std::size_t unstable = 0, no_temp = 0;
  for (const StaticAverage& s : all) {
    if (!std::isfinite(s.temp_mean_c)) {
      ++no_temp;
    } else if (s.temp_max_c - s.temp_min_c > o.max_interval_span_c) {
      ++unstable;
    } else {
      iv.push_back(s);
    }
  }
  if (unstable > 0) {
    std::ostringstream m;
    m << unstable << " static intervals skipped: sensor temperature spans more than " << o.max_interval_span_c
      << " °C (not settled)";
    t.notes.push_back(m.str());
  }
  if (iv.empty())
    throw InputError(method + ": no static interval with a settled sensor temperature (" + std::to_string(no_temp) +
                     " without temp_c, " + std::to_string(unstable) + " not settled)");
  return iv;
}

/// Temperature groups (indices into iv): sorted mean temperatures, split at gaps.
std::vector<std::vector<std::size_t>> temperature_groups(const std::vector<StaticAverage>& iv,
                                                         const ThermalOptions& o) {
  std::vector<std::size_t> order(iv.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return iv[a].temp_mean_c < iv[b].temp_mean_c; });
  std::vector<std::vector<std::size_t>> groups(1);
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (k > 0 && iv[order[k]].temp_mean_c - iv[order[k - 1]].temp_mean_c > o.temperature_tolerance_c) groups.emplace_back();
    groups.back().push_back(order[k]);
  }
  return groups;
}

/// The repetitions of one temperature group: its members in time order
/// (sorted in place), the settling holds left out (noted).
std::vector<std::vector<StaticAverage>> group_repetitions(std::vector<std::size_t>& members,
                                                          const std::vector<StaticAverage>& iv,
                                                          const std::vector<int>& pose, const ThermalOptions& o,
                                                          ThermalCalibration& t) {
  std::sort(members.begin(), members.end(), [&](std::size_t a, std::size_t b) { return iv[a].t_start_s < iv[b].t_start_s; });
  // Settling holds (much longer than the pose holds) are not part of the sequence.
  std::vector<double> dur;
  for (std::size_t idx : members) dur.push_back(iv[idx].duration_s());
  std::nth_element(dur.begin(), dur.begin() + static_cast<long>(dur.size() / 2), dur.end());
  const double max_dur = o.max_duration_factor * dur[dur.size() / 2];
  std::size_t long_holds = 0;
  // Repetitions: a new one starts where a pose recurs.
  std::vector<std::vector<StaticAverage>> reps(1);
  std::set<int> seen;
  for (std::size_t idx : members) {
    if (iv[idx].duration_s() > max_dur) {
      ++long_holds;
      continue;
    }
    if (seen.count(pose[idx]) != 0) {
      reps.emplace_back();
      seen.clear();
    }
    seen.insert(pose[idx]);
    reps.back().push_back(iv[idx]);
  }
  if (long_holds > 0) {
    std::ostringstream m;
    m.precision(4);
    m << "temperature " << iv[members.front()].temp_mean_c << " °C: " << long_holds
      << " long hold(s) (settling) left out of the repetitions";
    t.notes.push_back(m.str());
  }
  return reps;
}

/// BSC/BSSC of each repetition of group g (mean temperature of its first
/// interval temp_c, for the notes): one ThermalPoint per successful fit,
/// a note per failure.
void fit_repetitions(const std::vector<std::vector<StaticAverage>>& reps, std::size_t g, double temp_c,
                     const ThermalOptions& o, ThermalCalibration& t) {
  int ok = 0;
  for (std::size_t r = 0; r < reps.size(); ++r) {
    try {
      const BscResult fit = fit_bsc(reps[r], o.bsc);
      ThermalPoint p;
      p.group = static_cast<int>(g);
      p.repetition = ok++;
      p.temp_c = fit.temp_mean_c;
      p.parameters = fit.parameters;
      p.sigmas = fit.sigmas();
      p.gyro_bias_radps = fit.gyro_bias_radps;
      p.gyro_sigma_radps = fit.gyro_bias_sigma_radps;
      p.rms_residual_mps2 = fit.rms_residual_mps2;
      p.intervals = fit.intervals;
      t.points.push_back(p);
    } catch (const InputError& e) {
      std::ostringstream m;
      m.precision(4);
      m << "temperature " << temp_c << " °C, run " << r << " (" << reps[r].size()
        << " intervals) skipped: " << e.what();
      t.notes.push_back(m.str());
    }
  }
}

/// Group statistics (renumbers the groups that have fits) and the pooled
/// repeatability of the u parameters.
void group_statistics(int u, ThermalCalibration& t) {
  std::vector<int> group_ids;
  for (const ThermalPoint& p : t.points)
    if (group_ids.empty() || group_ids.back() != p.group) group_ids.push_back(p.group);
  Eigen::VectorXd pooled_ss = Eigen::VectorXd::Zero(u);
  double pooled_dof = 0.0;
  for (std::size_t gi = 0; gi < group_ids.size(); ++gi) {
    ThermalGroup gr;
    gr.mean = Eigen::VectorXd::Zero(u);
    double tsum = 0.0;
    for (ThermalPoint& p : t.points)
      if (p.group == group_ids[gi]) {
        p.group = static_cast<int>(gi);
        gr.mean += p.parameters;
        tsum += p.temp_c;
        ++gr.repetitions;
      }
    gr.mean /= gr.repetitions;
    gr.temp_c = tsum / gr.repetitions;
    Eigen::VectorXd ss = Eigen::VectorXd::Zero(u);
    for (const ThermalPoint& p : t.points)
      if (p.group == static_cast<int>(gi)) ss += (p.parameters - gr.mean).cwiseAbs2();
    gr.stddev = gr.repetitions > 1 ? Eigen::VectorXd((ss / (gr.repetitions - 1)).cwiseSqrt())
                                   : Eigen::VectorXd::Constant(u, kNaN);
    pooled_ss += ss;
    pooled_dof += gr.repetitions - 1;
    t.groups.push_back(gr);
  }
  t.repeatability = pooled_dof > 0 ? Eigen::VectorXd((pooled_ss / pooled_dof).cwiseSqrt()) : Eigen::VectorXd::Constant(u, kNaN);
}

/// The calibrated range, T_ref, the degree and the polynomial of each of
/// the u parameters.
void fit_parameter_polynomials(int u, const ThermalOptions& o, ThermalCalibration& t) {
  t.temp_min_c = t.groups.front().temp_c;
  t.temp_max_c = t.groups.back().temp_c;
  for (const ThermalPoint& p : t.points) {
    t.temp_min_c = std::min(t.temp_min_c, p.temp_c);
    t.temp_max_c = std::max(t.temp_max_c, p.temp_c);
  }
  t.ref_c = 0.5 * (t.temp_min_c + t.temp_max_c);
  t.degree = std::min(o.degree, static_cast<int>(t.groups.size()) - 1);
  if (t.degree < o.degree)
    t.notes.push_back("polynomial degree reduced to " + std::to_string(t.degree) + " (" +
                      std::to_string(t.groups.size()) + " temperatures)");
  std::vector<double> x;
  for (const ThermalPoint& p : t.points) x.push_back(p.temp_c);
  t.fit_rms = Eigen::VectorXd::Zero(u);
  for (int j = 0; j < u; ++j) {
    std::vector<double> y, sy, cs;
    for (const ThermalPoint& p : t.points) {
      y.push_back(p.parameters[j]);
      sy.push_back(p.sigmas[j]);
    }
    double rms = 0.0;
    t.coeffs.push_back(fit_polynomial(x, y, sy, t.ref_c, t.degree, cs, rms));
    t.coeff_sigmas.push_back(cs);
    t.fit_rms[j] = rms;
  }
}

/// Gyro biases: weighted mean of the fits (no thermal model at this level).
void mean_gyro_bias(ThermalCalibration& t) {
  Eigen::Vector3d wsum = Eigen::Vector3d::Zero(), bsum = Eigen::Vector3d::Zero();
  for (const ThermalPoint& p : t.points)
    if (p.gyro_sigma_radps.allFinite() && (p.gyro_sigma_radps.array() > 0.0).all()) {
      const Eigen::Vector3d w = p.gyro_sigma_radps.cwiseAbs2().cwiseInverse();
      wsum += w;
      bsum += w.cwiseProduct(p.gyro_bias_radps);
    }
  if ((wsum.array() > 0.0).all()) {
    t.gyro_bias_radps = bsum.cwiseQuotient(wsum);
    t.gyro_sigma_radps = wsum.cwiseInverse().cwiseSqrt();
    t.gyro_applied = (t.gyro_bias_radps.cwiseAbs().array() > kGyroSignificance * t.gyro_sigma_radps.array()).any();
  }
}

}  // namespace

// ----------------------------------------------------------------------------

ThermalCalibration fit_thermal_bsc(const std::vector<StaticAverage>& all, const ThermalOptions& o) {
  ThermalCalibration t;
  t.model = o.bsc.asymmetric ? "bssc" : "bsc";
  t.gravity_mps2 = o.bsc.gravity_mps2;
  t.parameter_names = bsc_parameter_names(o.bsc.asymmetric);
  const std::string method = "thermal " + t.model;
  const std::vector<StaticAverage> iv = settled_intervals(all, o, method, t);
  std::vector<std::vector<std::size_t>> groups = temperature_groups(iv, o);
  const std::vector<int> pose = group_poses(iv, o.bsc.pose_separation_deg * M_PI / 180.0);
  const int u = o.bsc.asymmetric ? 12 : 9;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    std::vector<std::size_t>& members = groups[g];
    const std::vector<std::vector<StaticAverage>> reps = group_repetitions(members, iv, pose, o, t);
    fit_repetitions(reps, g, iv[members.front()].temp_mean_c, o, t);
  }
  if (t.points.empty())
    throw InputError(method + ": no temperature gave a " + t.model + " fit (" + std::to_string(iv.size()) +
                     " settled intervals): " + (t.notes.empty() ? std::string() : t.notes.back()));
  // A temperature model needs temperatures to fit: one oven temperature
  // leaves its slope and every scatter statistic undetermined (it wrote
  // "sd nan" into the document).
  // Temperature groups (split at gaps over temperature_tolerance_c) that gave a fit.
  const bool one_group = std::all_of(t.points.begin(), t.points.end(),
                                     [&](const ThermalPoint& p) { return p.group == t.points.front().group; });
  if (one_group)
    throw InputError(method + ": the session holds one temperature (" + std::to_string(t.points.front().temp_c) +
                     " degC) where a thermal model needs two or more; calibrate it with --method " + t.model +
                     " (a fixed-temperature model), or add oven temperatures");
  group_statistics(u, t);
  fit_parameter_polynomials(u, o, t);
  mean_gyro_bias(t);
  return t;
}

ThermalCalibration fit_thermal_zbias(const std::vector<StaticAverage>& chunks, const ThermalOptions& o) {
  ThermalCalibration t;
  t.model = "zbias";
  t.gravity_mps2 = o.bsc.gravity_mps2;
  const double g = o.bsc.gravity_mps2;
  if (!(std::isfinite(g) && g > 0.0))
    throw InputError("thermal zbias: the local scalar gravity is required (lab.json site.gravity_mps2 or --gravity-mps2)");
  const double cos_tilt = std::cos(o.zbias_max_tilt_deg * M_PI / 180.0);
  std::vector<double> x, y;
  for (const StaticAverage& c : chunks) {
    if (!std::isfinite(c.temp_mean_c)) continue;
    const Eigen::Vector3d f = c.f_mps2;
    if (-f.z() / f.norm() < cos_tilt) continue;
    const double h2 = f.x() * f.x() + f.y() * f.y();
    x.push_back(c.temp_mean_c);
    y.push_back(f.z() + std::sqrt(g * g - h2));
  }
  if (x.empty())
    throw InputError("thermal zbias: no static chunk with temp_c and the Z axis within " +
                     std::to_string(o.zbias_max_tilt_deg) + " deg of down");
  std::vector<double> sorted = x;
  std::sort(sorted.begin(), sorted.end());
  int distinct = 1;
  for (std::size_t k = 1; k < sorted.size(); ++k)
    if (sorted[k] - sorted[k - 1] > kDistinctTemperature_c) ++distinct;
  t.temp_min_c = sorted.front();
  t.temp_max_c = sorted.back();
  t.ref_c = 0.5 * (t.temp_min_c + t.temp_max_c);
  if (distinct < 2)
    throw InputError("thermal zbias: the session holds one temperature (" + std::to_string(sorted.front()) +
                     " degC) where a Z-bias polynomial in temperature needs two or more");
  t.degree = std::min(o.zbias_degree, distinct - 1);
  if (t.degree < o.zbias_degree)
    t.notes.push_back("Z-bias degree reduced to " + std::to_string(t.degree) + " (" + std::to_string(distinct) +
                      " distinct temperatures)");
  t.zbias_coeffs = fit_polynomial(x, y, {}, t.ref_c, t.degree, t.zbias_coeff_sigmas, t.zbias_rms_mps2);
  t.zbias_samples = static_cast<int>(x.size());
  return t;
}

}  // namespace strapgrav
