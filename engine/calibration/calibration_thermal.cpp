// Thermal calibration: per-temperature BSC/BSSC polynomials and the 1-D
// Z-bias approach (see calibration_thermal.hpp).
#include "engine/calibration/calibration_thermal.hpp"
#include "engine/core/units.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <sstream>


namespace strapgrav {

namespace {

/// Temperatures closer than this count as one for the degree of the 1-D fit, °C.
constexpr double kDistinctTemperature_c = 0.05;
/// Significance of an applied gyro bias, in σ.
constexpr double kGyroSignificance = 3.0;

/// Document unit of a BSC parameter: group key, axis key, factor SI → document.
struct ParamUnit {
  std::string group;
  std::string axis;
  double factor;
};

ParamUnit param_unit(const std::string& name) {
  const auto axis = name.substr(name.rfind('_') + 1);
  if (name.rfind("bias_", 0) == 0) return {"bias_ug", axis, 1.0 / kMicroG_mps2};
  if (name.rfind("scale_negative_", 0) == 0) return {"scale_negative_ppm", axis, 1e6};
  if (name.rfind("scale_", 0) == 0) return {"scale_ppm", axis, 1e6};
  if (name.rfind("nonorth_", 0) == 0) return {"nonorth_arcsec", axis, 1.0 / kArcsec_rad};
  throw InputError("calibration: unknown parameter " + name);
}

/// {"bias_ug": {"x": value(j, factor), …}, …} for the parameters.
template <class F>
nlohmann::json param_layout(const std::vector<std::string>& names, F value) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t k = 0; k < names.size(); ++k) {
    const ParamUnit u = param_unit(names[k]);
    j[u.group][u.axis] = value(k, u.factor);
  }
  return j;
}

/// Reads a param_layout object; returns each parameter's raw value (strict).
std::vector<nlohmann::json> read_param_layout(JsonObject& o, const std::vector<std::string>& names) {
  std::vector<nlohmann::json> out(names.size());
  std::vector<std::string> groups;
  for (const auto& n : names) {
    const std::string g = param_unit(n).group;
    if (std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
  }
  for (const std::string& g : groups) {
    JsonObject go = o.object(g);
    for (std::size_t k = 0; k < names.size(); ++k) {
      const ParamUnit u = param_unit(names[k]);
      if (u.group != g) continue;
      const nlohmann::json* v = go.raw(u.axis);
      if (v == nullptr) go.fail(u.axis, "missing required field");
      out[k] = *v;
    }
    go.finish();
  }
  o.finish();
  return out;
}

nlohmann::json num_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

double json_number(const nlohmann::json& v, const std::string& what) {
  if (v.is_null()) return kNaN;
  if (!v.is_number()) throw InputError(what + ": expected a number");
  return v.get<double>();
}

std::vector<double> json_numbers(const nlohmann::json& v, const std::string& what) {
  if (!v.is_array()) throw InputError(what + ": expected an array of numbers");
  std::vector<double> out;
  for (const auto& x : v) out.push_back(json_number(x, what));
  return out;
}

/// A vector of parameters (SI) as a layout of numbers.
nlohmann::json params_json(const std::vector<std::string>& names, const Eigen::VectorXd& v) {
  return param_layout(names, [&](std::size_t k, double f) {
    return num_or_null(v[static_cast<Eigen::Index>(k)] * f);
  });
}

Eigen::VectorXd params_from_json(JsonObject& o, const std::vector<std::string>& names) {
  const auto raw = read_param_layout(o, names);
  Eigen::VectorXd v(static_cast<Eigen::Index>(names.size()));
  for (std::size_t k = 0; k < names.size(); ++k)
    v[static_cast<Eigen::Index>(k)] = json_number(raw[k], o.path() + "." + names[k]) / param_unit(names[k]).factor;
  return v;
}

Eigen::Vector3d vec3(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

}  // namespace

// ----------------------------------------------------------------------------

double eval_polynomial(const std::vector<double>& c, double x, double x_ref) {
  const double d = x - x_ref;
  double acc = 0.0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) acc = acc * d + *it;
  return acc;
}

std::vector<double> fit_polynomial(const std::vector<double>& x, const std::vector<double>& y,
                                   const std::vector<double>& sigma_y, double x_ref, int degree,
                                   std::vector<double>& coeff_sigma, double& rms) {
  const auto n = static_cast<Eigen::Index>(x.size());
  const Eigen::Index m = degree + 1;
  if (n < m) throw InputError("polynomial fit: " + std::to_string(n) + " points for degree " + std::to_string(degree));
  Eigen::MatrixXd v(n, m);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double d = x[static_cast<std::size_t>(i)] - x_ref;
    double p = 1.0;
    for (Eigen::Index k = 0; k < m; ++k, p *= d) v(i, k) = p;
    b[i] = y[static_cast<std::size_t>(i)];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(v);
  if (qr.rank() < m)
    throw InputError("polynomial fit: the temperatures do not determine a degree-" + std::to_string(degree) + " polynomial");
  const Eigen::VectorXd c = qr.solve(b);
  const Eigen::VectorXd r = v * c - b;
  rms = std::sqrt(r.squaredNorm() / static_cast<double>(n));
  const Eigen::MatrixXd q = (v.transpose() * v).inverse();
  Eigen::MatrixXd cov;
  if (n > m) {
    cov = q * (r.squaredNorm() / static_cast<double>(n - m));
  } else if (sigma_y.size() == x.size()) {
    Eigen::VectorXd s2(n);
    for (Eigen::Index i = 0; i < n; ++i) s2[i] = sigma_y[static_cast<std::size_t>(i)] * sigma_y[static_cast<std::size_t>(i)];
    cov = q * v.transpose() * s2.asDiagonal() * v * q;
  } else {
    cov = Eigen::MatrixXd::Constant(m, m, kNaN);
  }
  coeff_sigma.assign(static_cast<std::size_t>(m), kNaN);
  for (Eigen::Index k = 0; k < m; ++k) coeff_sigma[static_cast<std::size_t>(k)] = std::sqrt(cov(k, k));
  return {c.data(), c.data() + c.size()};
}

// ----------------------------------------------------------------------------

double ThermalCalibration::clamp_temperature(double temp_c, bool* clamped) const {
  double t = temp_c;
  bool c = false;
  if (!std::isfinite(t)) {
    t = ref_c;
    c = true;
  } else if (t < temp_min_c) {
    t = temp_min_c;
    c = true;
  } else if (t > temp_max_c) {
    t = temp_max_c;
    c = true;
  }
  if (clamped != nullptr) *clamped = c;
  return t;
}

AccelBscModel ThermalCalibration::model_at(double temp_c, bool* clamped) const {
  // Per sample in processing: no allocation; parameter order of bsc_parameter_names().
  const double t = clamp_temperature(temp_c, clamped);
  AccelBscModel m;
  Eigen::Vector3d* part[4] = {&m.bias_mps2, &m.scale, &m.nonorth_rad, &m.scale_negative};
  for (std::size_t j = 0; j < coeffs.size() && j < 12; ++j)
    (*part[j / 3])[static_cast<Eigen::Index>(j % 3)] = eval_polynomial(coeffs[j], t, ref_c);
  return m;
}

double ThermalCalibration::zbias_at(double temp_c, bool* clamped) const {
  return eval_polynomial(zbias_coeffs, clamp_temperature(temp_c, clamped), ref_c);
}

// ----------------------------------------------------------------------------

ThermalCalibration fit_thermal_bsc(const std::vector<StaticAverage>& all, const ThermalOptions& o) {
  ThermalCalibration t;
  t.model = o.bsc.asymmetric ? "bssc" : "bsc";
  t.gravity_mps2 = o.bsc.gravity_mps2;
  t.parameter_names = bsc_parameter_names(o.bsc.asymmetric);
  const std::string method = "thermal " + t.model;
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
  // Temperature groups: sorted mean temperatures, split at gaps.
  std::vector<std::size_t> order(iv.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return iv[a].temp_mean_c < iv[b].temp_mean_c; });
  std::vector<std::vector<std::size_t>> groups(1);
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (k > 0 && iv[order[k]].temp_mean_c - iv[order[k - 1]].temp_mean_c > o.temperature_tolerance_c) groups.emplace_back();
    groups.back().push_back(order[k]);
  }
  const std::vector<int> pose = group_poses(iv, o.bsc.pose_separation_deg * M_PI / 180.0);
  const int u = o.bsc.asymmetric ? 12 : 9;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    std::vector<std::size_t>& members = groups[g];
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
        m << "temperature " << iv[members.front()].temp_mean_c << " °C, run " << r << " (" << reps[r].size()
          << " intervals) skipped: " << e.what();
        t.notes.push_back(m.str());
      }
    }
  }
  if (t.points.empty())
    throw InputError(method + ": no temperature gave a " + t.model + " fit (" + std::to_string(iv.size()) +
                     " settled intervals): " + (t.notes.empty() ? std::string() : t.notes.back()));
  // Group statistics (renumber the groups that have fits).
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
  // Polynomials.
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
  // Gyro biases: weighted mean of the fits (no thermal model at this level).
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
  t.degree = std::min(o.zbias_degree, distinct - 1);
  if (t.degree < o.zbias_degree)
    t.notes.push_back("Z-bias degree reduced to " + std::to_string(t.degree) + " (" + std::to_string(distinct) +
                      " distinct temperatures)");
  t.zbias_coeffs = fit_polynomial(x, y, {}, t.ref_c, t.degree, t.zbias_coeff_sigmas, t.zbias_rms_mps2);
  t.zbias_samples = static_cast<int>(x.size());
  return t;
}

// ----------------------------------------------------------------------------

nlohmann::json to_json(const ThermalCalibration& t) {
  nlohmann::json j = {{"model", t.model},     {"ref_c", t.ref_c},   {"temp_min_c", t.temp_min_c},
                      {"temp_max_c", t.temp_max_c}, {"degree", t.degree}, {"gravity_mps2", num_or_null(t.gravity_mps2)},
                      {"notes", t.notes}};
  if (t.is_zbias()) {
    nlohmann::json c = nlohmann::json::array(), s = nlohmann::json::array();
    for (double v : t.zbias_coeffs) c.push_back(v / kMicroG_mps2);
    for (double v : t.zbias_coeff_sigmas) s.push_back(num_or_null(v / kMicroG_mps2));
    j["zbias_coeffs_ug"] = c;
    j["zbias_coeff_sigmas_ug"] = s;
    j["samples"] = t.zbias_samples;
    j["rms_ug"] = num_or_null(t.zbias_rms_mps2 / kMicroG_mps2);
    return j;
  }
  const auto& names = t.parameter_names;
  j["polynomials"] = param_layout(names, [&](std::size_t k, double f) {
    nlohmann::json a = nlohmann::json::array();
    for (double c : t.coeffs[k]) a.push_back(c * f);
    return a;
  });
  j["polynomial_sigmas"] = param_layout(names, [&](std::size_t k, double f) {
    nlohmann::json a = nlohmann::json::array();
    for (double c : t.coeff_sigmas[k]) a.push_back(num_or_null(c * f));
    return a;
  });
  nlohmann::json points = nlohmann::json::array();
  for (const ThermalPoint& p : t.points)
    points.push_back({{"group", p.group},
                      {"repetition", p.repetition},
                      {"temp_c", p.temp_c},
                      {"intervals", p.intervals},
                      {"rms_residual_ug", p.rms_residual_mps2 / kMicroG_mps2},
                      {"parameters", params_json(names, p.parameters)},
                      {"sigmas", params_json(names, p.sigmas)},
                      {"gyro_bias_deg_per_h",
                       {p.gyro_bias_radps.x() / kDegPerHour_radps, p.gyro_bias_radps.y() / kDegPerHour_radps,
                        p.gyro_bias_radps.z() / kDegPerHour_radps}}});
  j["points"] = points;
  nlohmann::json groups = nlohmann::json::array();
  for (const ThermalGroup& g : t.groups)
    groups.push_back({{"temp_c", g.temp_c},
                      {"repetitions", g.repetitions},
                      {"mean", params_json(names, g.mean)},
                      {"stddev", params_json(names, g.stddev)}});
  j["groups"] = groups;
  j["repeatability"] = params_json(names, t.repeatability);
  j["fit_rms"] = params_json(names, t.fit_rms);
  const Eigen::Vector3d bg = t.gyro_bias_radps / kDegPerHour_radps, sg = t.gyro_sigma_radps / kDegPerHour_radps;
  j["gyro"] = {{"bias_deg_per_h", {bg.x(), bg.y(), bg.z()}},
               {"sigma_deg_per_h", {num_or_null(sg.x()), num_or_null(sg.y()), num_or_null(sg.z())}},
               {"applied", t.gyro_applied}};
  return j;
}

ThermalCalibration thermal_calibration_from_json(JsonObject& o) {
  ThermalCalibration t;
  t.model = o.string_or("model", "bssc", {"bsc", "bssc", "zbias"});
  t.ref_c = o.number("ref_c", -100.0, 200.0);
  t.temp_min_c = o.number("temp_min_c", -100.0, 200.0);
  t.temp_max_c = o.number("temp_max_c", t.temp_min_c, 200.0);
  t.degree = static_cast<int>(o.integer("degree", 0, 10));
  if (const nlohmann::json* g = o.raw("gravity_mps2")) t.gravity_mps2 = json_number(*g, o.path_of("gravity_mps2"));
  if (const nlohmann::json* n = o.raw("notes")) {
    if (!n->is_array()) o.fail("notes", "expected an array of strings");
    for (const auto& s : *n)
      if (s.is_string()) t.notes.push_back(s.get<std::string>());
  }
  const auto check_len = [&](const std::vector<double>& c, const std::string& key) {
    if (c.size() != static_cast<std::size_t>(t.degree + 1))
      o.fail(key, "expected degree + 1 = " + std::to_string(t.degree + 1) + " coefficients");
  };
  if (t.is_zbias()) {
    for (double c : o.number_list("zbias_coeffs_ug")) t.zbias_coeffs.push_back(c * kMicroG_mps2);
    check_len(t.zbias_coeffs, "zbias_coeffs_ug");
    if (const nlohmann::json* s = o.raw("zbias_coeff_sigmas_ug"))
      for (double c : json_numbers(*s, o.path_of("zbias_coeff_sigmas_ug"))) t.zbias_coeff_sigmas.push_back(c * kMicroG_mps2);
    t.zbias_samples = static_cast<int>(o.integer_or("samples", 0, 0));
    if (const nlohmann::json* r = o.raw("rms_ug")) t.zbias_rms_mps2 = json_number(*r, o.path_of("rms_ug")) * kMicroG_mps2;
    o.finish();
    return t;
  }
  t.parameter_names = bsc_parameter_names(t.model == "bssc");
  const auto& names = t.parameter_names;
  const auto u = static_cast<Eigen::Index>(names.size());
  {
    JsonObject p = o.object("polynomials");
    const auto raw = read_param_layout(p, names);
    for (std::size_t k = 0; k < names.size(); ++k) {
      std::vector<double> c = json_numbers(raw[k], p.path() + "." + names[k]);
      check_len(c, "polynomials." + names[k]);
      for (double& v : c) {
        if (!std::isfinite(v)) p.fail(names[k], "coefficients must be finite");
        v /= param_unit(names[k]).factor;
      }
      t.coeffs.push_back(c);
    }
  }
  if (o.has("polynomial_sigmas")) {
    JsonObject p = o.object("polynomial_sigmas");
    const auto raw = read_param_layout(p, names);
    for (std::size_t k = 0; k < names.size(); ++k) {
      std::vector<double> c = json_numbers(raw[k], p.path() + "." + names[k]);
      for (double& v : c) v /= param_unit(names[k]).factor;
      t.coeff_sigmas.push_back(c);
    }
  }
  if (o.has("points"))
    for (JsonObject& p : o.objects("points")) {
      ThermalPoint tp;
      tp.group = static_cast<int>(p.integer("group", 0));
      tp.repetition = static_cast<int>(p.integer("repetition", 0));
      tp.temp_c = p.number("temp_c");
      tp.intervals = static_cast<int>(p.integer("intervals", 0));
      tp.rms_residual_mps2 = p.number("rms_residual_ug") * kMicroG_mps2;
      JsonObject pa = p.object("parameters");
      tp.parameters = params_from_json(pa, names);
      JsonObject ps = p.object("sigmas");
      tp.sigmas = params_from_json(ps, names);
      tp.gyro_bias_radps = vec3(p.numbers("gyro_bias_deg_per_h", 3)) * kDegPerHour_radps;
      p.finish();
      t.points.push_back(tp);
    }
  if (o.has("groups"))
    for (JsonObject& g : o.objects("groups")) {
      ThermalGroup tg;
      tg.temp_c = g.number("temp_c");
      tg.repetitions = static_cast<int>(g.integer("repetitions", 0));
      JsonObject m = g.object("mean");
      tg.mean = params_from_json(m, names);
      JsonObject s = g.object("stddev");
      tg.stddev = params_from_json(s, names);
      g.finish();
      t.groups.push_back(tg);
    }
  t.repeatability = Eigen::VectorXd::Constant(u, kNaN);
  t.fit_rms = Eigen::VectorXd::Constant(u, kNaN);
  if (o.has("repeatability")) {
    JsonObject r = o.object("repeatability");
    t.repeatability = params_from_json(r, names);
  }
  if (o.has("fit_rms")) {
    JsonObject r = o.object("fit_rms");
    t.fit_rms = params_from_json(r, names);
  }
  if (o.has("gyro")) {
    JsonObject g = o.object("gyro");
    t.gyro_bias_radps = vec3(g.numbers("bias_deg_per_h", 3)) * kDegPerHour_radps;
    if (const nlohmann::json* s = g.raw("sigma_deg_per_h")) {
      const auto v = json_numbers(*s, g.path_of("sigma_deg_per_h"));
      if (v.size() == 3) t.gyro_sigma_radps = vec3(v) * kDegPerHour_radps;
    }
    t.gyro_applied = g.boolean_or("applied", false);
    g.finish();
  }
  o.finish();
  return t;
}

}  // namespace strapgrav
