// IMU error specification, its JSON and the reference profiles (see imu_error_spec.hpp).
#include "engine/sensors/imu_error_spec.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "engine/sensors/detail/axis_names.hpp"

namespace strapgrav {

using detail::kAxisNames;

namespace {

/// Reference temperature of the profiles' thermal polynomials, °C.
constexpr double kProfileRefTemp_c = 20.0;

/// Field units of one triad's JSON keys and their SI values.
struct TriadUnits {
  std::string bias_key;   ///< turn-on bias key
  std::string bi_key;     ///< bias instability key
  std::string white_key;  ///< white noise key
  std::string rw_key;     ///< rate random walk key
  std::string temp_unit;  ///< suffix of coeffs_/table_ in bias_vs_temp
  std::string quant_key;  ///< quantization key
  double bias_si;         ///< SI value of one bias unit
  double white_si;        ///< SI value of one white-noise unit
  double rw_si;           ///< SI value of one random-walk unit
};

const TriadUnits& accel_units() {
  static const TriadUnits u{"bias_ug",          "bias_instability_ug", "vrw_ug_per_rthz",
                            "random_walk_ug_per_rts", "ug",         "quantization_mps",
                            kMicroG_mps2,       kMicroG_mps2,          kMicroG_mps2};
  return u;
}

const TriadUnits& gyro_units() {
  static const TriadUnits u{"bias_deg_per_h",
                            "bias_instability_deg_per_h",
                            "arw_deg_per_rth",
                            "random_walk_deg_per_h_per_rth",
                            "deg_per_h",
                            "quantization_rad",
                            kDegPerHour_radps,
                            kDegPerRootHour_radprts,
                            kDegPerHourPerRootHour_radpsprts};
  return u;
}

/// A vector key: one number for all axes or [x, y, z]; field units × unit_si.
Eigen::Vector3d vec3_or(JsonObject& o, const std::string& key, const Eigen::Vector3d& def_si,
                        double unit_si, std::optional<double> min = {}) {
  if (!o.has(key)) return def_si;  // the default exactly, not through the unit
  const std::array<double, 3> v = o.triple_or(key, {}, min);
  return Eigen::Vector3d(v[0], v[1], v[2]) * unit_si;
}

nlohmann::json vec3_json(const Eigen::Vector3d& v_si, double unit_si) {
  return nlohmann::json::array({v_si.x() / unit_si, v_si.y() / unit_si, v_si.z() / unit_si});
}

/// Off-diagonal order of the 6-element misalignment form: xy, xz, yx, yz, zx, zy.
constexpr int kOffDiag[6][2] = {{0, 1}, {0, 2}, {1, 0}, {1, 2}, {2, 0}, {2, 1}};

Eigen::Matrix3d misalignment_or(JsonObject& o, const std::string& key,
                                const Eigen::Matrix3d& def_rad) {
  const nlohmann::json* v = o.raw(key);
  if (v == nullptr) return def_rad;
  const std::string form = "expected 6 off-diagonal values [xy, xz, yx, yz, zx, zy] or a 3x3 array";
  if (!v->is_array()) o.fail(key, form);
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  auto number_at = [&](const nlohmann::json& x, const std::string& sub) {
    if (!x.is_number() || !std::isfinite(x.get<double>())) o.fail(key + sub, "expected a finite number");
    return x.get<double>();
  };
  if (v->size() == 6) {
    for (std::size_t i = 0; i < 6; ++i)
      m(kOffDiag[i][0], kOffDiag[i][1]) = number_at((*v)[i], "[" + std::to_string(i) + "]");
  } else if (v->size() == 3) {
    for (std::size_t i = 0; i < 3; ++i) {
      const auto& row = (*v)[i];
      if (!row.is_array() || row.size() != 3) o.fail(key + "[" + std::to_string(i) + "]", form);
      for (std::size_t j = 0; j < 3; ++j) {
        const double x = number_at(row[j], "[" + std::to_string(i) + "][" + std::to_string(j) + "]");
        if (i != j) m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = x;
      }
    }
  } else {
    o.fail(key, form);
  }
  return m * kArcsec_rad;
}

nlohmann::json misalignment_json(const Eigen::Matrix3d& m_rad) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& ij : kOffDiag) a.push_back(m_rad(ij[0], ij[1]) / kArcsec_rad);
  return a;
}

/// A thermal model object {"x": {...}, "y": ..., "z": ...}; when present it
/// replaces the default entirely.
std::array<TemperaturePoly, 3> thermal_or(JsonObject& o, const std::string& key,
                                          const std::string& unit, double unit_si,
                                          const std::array<TemperaturePoly, 3>& def) {
  if (!o.has(key)) return def;
  JsonObject t = o.object(key);
  std::array<TemperaturePoly, 3> out;
  const std::string coeffs_key = "coeffs_" + unit;
  const std::string table_key = "table_" + unit;
  for (int k = 0; k < 3; ++k) {
    if (!t.has(kAxisNames[k])) continue;
    JsonObject a = t.object(kAxisNames[k]);
    TemperaturePoly& p = out[static_cast<std::size_t>(k)];
    const bool poly = a.has(coeffs_key);
    const bool table = a.has("table_c");
    if (poly && table) a.fail("table_c", "give either " + coeffs_key + " or table_c/" + table_key + ", not both");
    if (poly) {
      p.ref_c = a.number_or("ref_c", kProfileRefTemp_c, -100.0, 200.0);
      for (double c : a.number_list(coeffs_key)) p.coeffs.push_back(c * unit_si);
    } else if (table) {
      p.table_c = a.number_list("table_c", 1);
      for (std::size_t i = 1; i < p.table_c.size(); ++i)
        if (!(p.table_c[i] > p.table_c[i - 1])) a.fail("table_c", "must be strictly increasing");
      for (double c : a.number_list(table_key)) p.table_value.push_back(c * unit_si);
      if (p.table_value.size() != p.table_c.size())
        a.fail(table_key, "must have as many values as table_c (" +
                              std::to_string(p.table_c.size()) + ")");
    } else {
      a.fail(coeffs_key, "missing: give " + coeffs_key + " (with ref_c) or table_c and " + table_key);
    }
    a.finish();
  }
  t.finish();
  return out;
}

nlohmann::json thermal_json(const std::array<TemperaturePoly, 3>& th, const std::string& unit,
                            double unit_si) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t k = 0; k < 3; ++k) {
    const TemperaturePoly& p = th[k];
    if (p.empty()) continue;
    nlohmann::json a;
    nlohmann::json vals = nlohmann::json::array();
    if (!p.table_c.empty()) {
      for (double v : p.table_value) vals.push_back(v / unit_si);
      a = {{"table_c", p.table_c}, {"table_" + unit, vals}};
    } else {
      for (double v : p.coeffs) vals.push_back(v / unit_si);
      a = {{"ref_c", p.ref_c}, {"coeffs_" + unit, vals}};
    }
    j[kAxisNames[k]] = a;
  }
  return j;
}

TriadErrorSpec triad_from_json(JsonObject& o, const TriadUnits& u, const TriadErrorSpec& base) {
  TriadErrorSpec t = base;
  t.bias = vec3_or(o, u.bias_key, t.bias, u.bias_si);
  t.bias_instability = vec3_or(o, u.bi_key, t.bias_instability, u.bias_si, 0.0);
  t.bias_corr_time_s = o.number_or("bias_corr_time_s", t.bias_corr_time_s, 1e-3, 1e9);
  t.white_noise = vec3_or(o, u.white_key, t.white_noise, u.white_si, 0.0);
  t.random_walk = vec3_or(o, u.rw_key, t.random_walk, u.rw_si, 0.0);
  t.scale_ppm = vec3_or(o, "scale_ppm", t.scale_ppm, 1.0);
  t.scale_negative_ppm = vec3_or(o, "scale_negative_ppm", t.scale_negative_ppm, 1.0);
  t.misalignment_rad = misalignment_or(o, "misalignment_arcsec", t.misalignment_rad);
  t.bias_vs_temp = thermal_or(o, "bias_vs_temp", u.temp_unit, u.bias_si, t.bias_vs_temp);
  t.scale_vs_temp_ppm = thermal_or(o, "scale_vs_temp_ppm", "ppm", 1.0, t.scale_vs_temp_ppm);
  t.quantization = o.number_or(u.quant_key, t.quantization, 0.0, 1.0);
  o.finish();
  return t;
}

nlohmann::json triad_json(const TriadErrorSpec& t, const TriadUnits& u) {
  return {{u.bias_key, vec3_json(t.bias, u.bias_si)},
          {u.bi_key, vec3_json(t.bias_instability, u.bias_si)},
          {"bias_corr_time_s", t.bias_corr_time_s},
          {u.white_key, vec3_json(t.white_noise, u.white_si)},
          {u.rw_key, vec3_json(t.random_walk, u.rw_si)},
          {"scale_ppm", vec3_json(t.scale_ppm, 1.0)},
          {"scale_negative_ppm", vec3_json(t.scale_negative_ppm, 1.0)},
          {"misalignment_arcsec", misalignment_json(t.misalignment_rad)},
          {"bias_vs_temp", thermal_json(t.bias_vs_temp, u.temp_unit, u.bias_si)},
          {"scale_vs_temp_ppm", thermal_json(t.scale_vs_temp_ppm, "ppm", 1.0)},
          {u.quant_key, t.quantization}};
}

/// Misalignment from the six off-diagonal values in arcsec (xy, xz, yx, yz, zx, zy).
Eigen::Matrix3d misalignment_arcsec(const std::array<double, 6>& a) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < 6; ++i) m(kOffDiag[i][0], kOffDiag[i][1]) = a[i] * kArcsec_rad;
  return m;
}

/// Linear (+ quadratic) thermal polynomial in field units × unit_si.
TemperaturePoly poly(std::vector<double> coeffs, double unit_si) {
  TemperaturePoly p;
  p.ref_c = kProfileRefTemp_c;
  for (double& c : coeffs) c *= unit_si;
  p.coeffs = std::move(coeffs);
  return p;
}

ImuErrorSpec navigation_grade() {
  ImuErrorSpec s;
  s.profile = "navigation-grade";
  TriadErrorSpec& a = s.accel;
  a.bias = Eigen::Vector3d(15.0, -10.0, 20.0) * kMicroG_mps2;
  // In-run wander from the reference campaign (METHODS.md, Chile 2013,
  // iNAT-RQH class): after the look-up calibration the closures were
  // 1.74 mGal RMS over flights of 6.6 h mean, so the wander alone is at most
  // 1.74²/6.6 ≈ 0.46 µg²/h as a random walk. A Gauss–Markov bias of
  // σ = 1.076·B (kGaussMarkovSigmaPerBiasInstability) and τc = 8 h moves by
  // 2σ²/τc = 0.29 µg²/h for B = 1 µg, leaving the rest of Chile's residual
  // to the calibration; B = 2 µg (1.16 µg²/h, about 2.3 mGal RMS
  // closures on Chile's flights) would be a worse sensor than the reference.
  a.bias_instability = Eigen::Vector3d::Constant(1.0 * kMicroG_mps2);
  a.bias_corr_time_s = 8.0 * 3600.0;
  a.white_noise = Eigen::Vector3d::Constant(4.0 * kMicroG_mps2);
  a.scale_ppm = Eigen::Vector3d(40.0, -30.0, 50.0);
  a.scale_negative_ppm = Eigen::Vector3d(5.0, -5.0, 8.0);
  a.misalignment_rad = misalignment_arcsec({8.0, -5.0, 6.0, 10.0, -7.0, 5.0});
  a.bias_vs_temp = {poly({0.4}, kMicroG_mps2), poly({-0.3}, kMicroG_mps2),
                    poly({1.5, 0.02}, kMicroG_mps2)};
  TriadErrorSpec& g = s.gyro;
  g.bias = Eigen::Vector3d(0.002, -0.003, 0.002) * kDegPerHour_radps;
  g.bias_instability = Eigen::Vector3d::Constant(0.003 * kDegPerHour_radps);
  g.bias_corr_time_s = 7200.0;
  g.white_noise = Eigen::Vector3d::Constant(0.002 * kDegPerRootHour_radprts);
  g.scale_ppm = Eigen::Vector3d(5.0, -4.0, 6.0);
  g.misalignment_rad = misalignment_arcsec({3.0, -4.0, 5.0, 3.0, -3.0, 4.0});
  return s;
}

ImuErrorSpec tactical_grade() {
  ImuErrorSpec s;
  s.profile = "tactical-grade";
  TriadErrorSpec& a = s.accel;
  a.bias = Eigen::Vector3d(800.0, -600.0, 1000.0) * kMicroG_mps2;
  a.bias_instability = Eigen::Vector3d::Constant(50.0 * kMicroG_mps2);
  a.bias_corr_time_s = 300.0;
  a.white_noise = Eigen::Vector3d::Constant(55.0 * kMicroG_mps2);
  a.scale_ppm = Eigen::Vector3d(300.0, -250.0, 350.0);
  a.scale_negative_ppm = Eigen::Vector3d(50.0, -40.0, 60.0);
  a.misalignment_rad = misalignment_arcsec({100.0, -60.0, 80.0, 120.0, -90.0, 70.0});
  a.bias_vs_temp = {poly({8.0}, kMicroG_mps2), poly({-6.0}, kMicroG_mps2),
                    poly({10.0}, kMicroG_mps2)};
  TriadErrorSpec& g = s.gyro;
  g.bias = Eigen::Vector3d(1.0, -0.8, 1.2) * kDegPerHour_radps;
  g.bias_instability = Eigen::Vector3d::Constant(1.0 * kDegPerHour_radps);
  g.bias_corr_time_s = 1800.0;
  g.white_noise = Eigen::Vector3d::Constant(0.125 * kDegPerRootHour_radprts);
  g.scale_ppm = Eigen::Vector3d(150.0, -120.0, 100.0);
  g.misalignment_rad = misalignment_arcsec({60.0, -80.0, 100.0, 70.0, -60.0, 90.0});
  return s;
}

}  // namespace

double TemperaturePoly::value(double temp_c) const {
  if (!table_c.empty()) {
    if (temp_c <= table_c.front()) return table_value.front();
    if (temp_c >= table_c.back()) return table_value.back();
    const auto it = std::upper_bound(table_c.begin(), table_c.end(), temp_c);
    const auto i = static_cast<std::size_t>(it - table_c.begin());  // table_c[i-1] <= T < table_c[i]
    const double w = (temp_c - table_c[i - 1]) / (table_c[i] - table_c[i - 1]);
    return table_value[i - 1] + w * (table_value[i] - table_value[i - 1]);
  }
  // Horner: Σ c_k d^(k+1) = d·(c_0 + d·(c_1 + …)).
  const double d = temp_c - ref_c;
  double acc = 0.0;
  for (auto it = coeffs.rbegin(); it != coeffs.rend(); ++it) acc = acc * d + *it;
  return acc * d;
}

const std::vector<std::string>& imu_profile_names() {
  static const std::vector<std::string> names{"navigation-grade", "tactical-grade", "ideal"};
  return names;
}

ImuErrorSpec imu_profile(const std::string& name) {
  if (name == "navigation-grade") return navigation_grade();
  if (name == "tactical-grade") return tactical_grade();
  if (name == "ideal") {
    ImuErrorSpec s;
    s.profile = "ideal";
    s.ideal = true;
    return s;
  }
  throw InputError("imu profile: unknown \"" + name +
                   "\" (known: navigation-grade, tactical-grade, ideal)");
}

ImuErrorSpec imu_error_spec_from_json(JsonObject& o) {
  const std::string profile = o.string_or("profile", "navigation-grade", imu_profile_names());
  ImuErrorSpec s = imu_profile(profile);
  s.ideal = o.boolean_or("ideal", s.ideal);
  s.time_offset_s = o.number_or("time_offset_s", s.time_offset_s, -10.0, 10.0);
  if (o.has("accel")) {
    JsonObject a = o.object("accel");
    s.accel = triad_from_json(a, accel_units(), s.accel);
  }
  if (o.has("gyro")) {
    JsonObject g = o.object("gyro");
    s.gyro = triad_from_json(g, gyro_units(), s.gyro);
  }
  o.finish();
  return s;
}

nlohmann::json to_json(const ImuErrorSpec& s) {
  return {{"profile", s.profile},
          {"ideal", s.ideal},
          {"time_offset_s", s.time_offset_s},
          {"accel", triad_json(s.accel, accel_units())},
          {"gyro", triad_json(s.gyro, gyro_units())}};
}

void check_triad_error_spec(const TriadErrorSpec& t, const std::string& name) {
  if (!(t.bias_corr_time_s > 0.0) && t.bias_instability.maxCoeff() > 0.0)
    throw InputError(name + ".bias_corr_time_s: must be > 0");
  if (t.bias_instability.minCoeff() < 0.0 || t.white_noise.minCoeff() < 0.0 ||
      t.random_walk.minCoeff() < 0.0)
    throw InputError(name + ": noise densities and bias instability must be >= 0");
  if (!(t.quantization >= 0.0)) throw InputError(name + ".quantization: must be >= 0");
  for (std::size_t k = 0; k < 3; ++k) {
    for (const TemperaturePoly* p : {&t.bias_vs_temp[k], &t.scale_vs_temp_ppm[k]}) {
      if (p->table_c.size() != p->table_value.size())
        throw InputError(name + ": temperature table of axis " + kAxisNames[k] +
                         " has unequal lengths");
      for (std::size_t i = 1; i < p->table_c.size(); ++i)
        if (!(p->table_c[i] > p->table_c[i - 1]))
          throw InputError(name + ": temperature table of axis " + kAxisNames[k] +
                           " must be strictly increasing");
    }
  }
}

}  // namespace strapgrav
