// The thermal calibration as a document payload (see thermal_document.hpp).
#include "engine/calibration/thermal_document.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "engine/calibration/calibration_bsc.hpp"
#include "engine/calibration/detail/document_json.hpp"
#include "engine/core/error.hpp"
#include "engine/core/units.hpp"

namespace strapgrav {

using detail::num_or_null;
using detail::vec3;

namespace {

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

/// Fails on `key` unless c holds degree + 1 coefficients.
void check_coeff_count(JsonObject& o, const std::vector<double>& c, int degree, const std::string& key) {
  if (c.size() != static_cast<std::size_t>(degree + 1))
    o.fail(key, "expected degree + 1 = " + std::to_string(degree + 1) + " coefficients");
}

/// The payload of the 1-D Z-bias model (after the common keys).
void read_zbias(JsonObject& o, ThermalCalibration& t) {
  for (double c : o.number_list("zbias_coeffs_ug")) t.zbias_coeffs.push_back(c * kMicroG_mps2);
  check_coeff_count(o, t.zbias_coeffs, t.degree, "zbias_coeffs_ug");
  if (const nlohmann::json* s = o.raw("zbias_coeff_sigmas_ug"))
    for (double c : json_numbers(*s, o.path_of("zbias_coeff_sigmas_ug"))) t.zbias_coeff_sigmas.push_back(c * kMicroG_mps2);
  t.zbias_samples = static_cast<int>(o.integer_or("samples", 0, 0));
  if (const nlohmann::json* r = o.raw("rms_ug")) t.zbias_rms_mps2 = json_number(*r, o.path_of("rms_ug")) * kMicroG_mps2;
}

/// The polynomials of the BSC/BSSC parameters and (optional) their σ.
void read_polynomials(JsonObject& o, const std::vector<std::string>& names, ThermalCalibration& t) {
  {
    JsonObject p = o.object("polynomials");
    const auto raw = read_param_layout(p, names);
    for (std::size_t k = 0; k < names.size(); ++k) {
      std::vector<double> c = json_numbers(raw[k], p.path() + "." + names[k]);
      check_coeff_count(o, c, t.degree, "polynomials." + names[k]);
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
}

/// The individual fits ("points") and the per-temperature statistics
/// ("groups"), both optional.
void read_points_and_groups(JsonObject& o, const std::vector<std::string>& names, ThermalCalibration& t) {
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
}

/// Repeatability and polynomial residuals (NaN when absent), the gyro biases.
void read_statistics_and_gyro(JsonObject& o, const std::vector<std::string>& names, ThermalCalibration& t) {
  const auto u = static_cast<Eigen::Index>(names.size());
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
}

}  // namespace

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
  if (t.is_zbias()) {
    read_zbias(o, t);
    o.finish();
    return t;
  }
  t.parameter_names = bsc_parameter_names(t.model == "bssc");
  const auto& names = t.parameter_names;
  read_polynomials(o, names, t);
  read_points_and_groups(o, names, t);
  read_statistics_and_gyro(o, names, t);
  o.finish();
  return t;
}

}  // namespace strapgrav
