// The look-up table as a document payload (see lut_document.hpp).
#include "engine/calibration/lut_document.hpp"

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/calibration/detail/document_json.hpp"
#include "engine/core/units.hpp"

namespace strapgrav {

namespace {

/// A row of layer weights sums to 1 (the table reproduces a constant); this much rounding is accepted.
constexpr double kLayerWeightSumTolerance = 1e-6;

/// JSON unit of an axis coordinate: degrees for R and P.
double axis_json_factor(char name) { return (name == 'R' || name == 'P') ? 1.0 / kDeg_rad : 1.0; }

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

/// The temperature layers (lookup_table.hpp LutThermalLayers); weights row-major, nodes × layers.
nlohmann::json layers_json(const LutThermalLayers& l) {
  nlohmann::json white = nlohmann::json::array(), w = nlohmann::json::array();
  for (double x : l.white_sigma_mps2) white.push_back(x / kMicroG_mps2);
  for (Eigen::Index n = 0; n < l.level_z_weights.rows(); ++n)
    for (Eigen::Index j = 0; j < l.level_z_weights.cols(); ++j) w.push_back(l.level_z_weights(n, j));
  return {{"temp_c", l.temp_c},   {"time_s", l.time_s},          {"white_sigma_ug", white},
          {"node_temp_c", l.node_temp_c}, {"level_z_weights", w}};
}

LutThermalLayers layers_from_json(JsonObject& o) {
  LutThermalLayers l;
  l.temp_c = o.number_list("temp_c", 2);
  l.time_s = o.number_list("time_s", 2);
  l.white_sigma_mps2 = o.number_list("white_sigma_ug", 2);
  l.node_temp_c = o.number_list("node_temp_c", 1);
  const std::vector<double> w = o.number_list("level_z_weights", 1);
  const std::size_t nl = l.temp_c.size(), nn = l.node_temp_c.size();
  if (l.time_s.size() != nl) o.fail("time_s", "expected one time per layer (" + std::to_string(nl) + ")");
  if (l.white_sigma_mps2.size() != nl) o.fail("white_sigma_ug", "expected one σ per layer (" + std::to_string(nl) + ")");
  for (double& x : l.white_sigma_mps2) {
    if (!(x >= 0.0)) o.fail("white_sigma_ug", "must be >= 0");
    x *= kMicroG_mps2;
  }
  for (std::size_t n = 1; n < nn; ++n)
    if (!(l.node_temp_c[n] > l.node_temp_c[n - 1])) o.fail("node_temp_c", "must increase");
  if (w.size() != nn * nl)
    o.fail("level_z_weights", "expected nodes x layers = " + std::to_string(nn * nl) + " numbers");
  l.level_z_weights.resize(static_cast<Eigen::Index>(nn), static_cast<Eigen::Index>(nl));
  for (std::size_t n = 0; n < nn; ++n) {
    double sum = 0.0;
    for (std::size_t j = 0; j < nl; ++j) sum += l.level_z_weights(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(j)) = w[n * nl + j];
    if (!(std::abs(sum - 1.0) < kLayerWeightSumTolerance))
      o.fail("level_z_weights", "row " + std::to_string(n) + " sums to " + std::to_string(sum) + ", not 1");
  }
  o.finish();
  return l;
}

}  // namespace

using detail::num_or_null;
using detail::number_or_null;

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
  nlohmann::json doc = {{"space", to_string(t.space)},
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
  if (!t.layers.empty()) doc["temperature_layers"] = layers_json(t.layers);
  return doc;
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
  if (o.has("temperature_layers")) {
    JsonObject lo = o.object("temperature_layers");
    t.layers = layers_from_json(lo);
  }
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
