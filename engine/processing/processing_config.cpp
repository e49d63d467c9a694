#include "engine/processing/processing_config.hpp"
#include "engine/core/units.hpp"

#include <GeographicLib/NormalGravity.hpp>
#include <cmath>
#include <filesystem>
#include <limits>

#include "engine/earth/earth.hpp"
#include "engine/sensors/imu_error_spec.hpp"
#include "engine/formats/json_reader.hpp"
#include "engine/formats/line_plan.hpp"
#include "engine/processing/thermal_calibration_variance.hpp"

namespace strapgrav {

namespace {

std::vector<double> positive3(JsonObject& o, const std::string& key, std::vector<double> def) {
  auto v = o.numbers_or(key, std::move(def));
  for (double x : v)
    if (!(x > 0.0)) o.fail(key, "values must be > 0");
  return v;
}

/// Floor of the filter's a-priori σ of the accelerometer biases. This is the
/// filter's prior, not a sensor number (those are the profile's,
/// sensors/imu_error_model.cpp): the filter does not know the turn-on bias of
/// the unit flown, only its class, so the prior covers the class's data-sheet
/// bias (25 µg for the navigation-grade HG9900 class, imu_error_model.hpp)
/// rather than the profile's one simulated unit ((15, −10, 20) µg), and is
/// three times the profile's largest turn-on bias where that is more.
constexpr double kAccelBiasPriorFloor_mps2 = 30.0 * kMicroG_mps2;
/// Floor of the filter's a-priori σ of the gyro biases (0.01 °/h), likewise
/// the filter's prior (three times the profile's largest turn-on bias where
/// that is more).
constexpr double kGyroBiasPriorFloor_radps = 0.01 * kDegPerHour_radps;
/// The a-priori bias σ is this many times the profile's largest turn-on bias
/// when that exceeds the floors.
constexpr double kBiasPriorPerTurnOnBias = 3.0;

/// Random-walk density equivalent over the flight to a Gauss–Markov bias of
/// steady-state σ and correlation time τ: q = σ·√(2/τ) (Gelb 1974, tab. 3.8-1).
double gm_as_random_walk(double sigma, double tau_s) {
  return tau_s > 0.0 ? sigma * std::sqrt(2.0 / tau_s) : 0.0;
}

/// The "imu" object: a profile's filter model with its values overridden.
FilterImuModel filter_imu_from_json(JsonObject im, const std::string& default_profile) {
  const std::string profile = im.string_or("profile", default_profile, imu_profile_names());
  FilterImuModel m = filter_imu_model(profile);
  m.vrw_mps_per_rts = im.number_or("vrw_ug_per_rthz", m.vrw_mps_per_rts / kMicroG_mps2, 1e-6, 1e5) * kMicroG_mps2;
  m.arw_rad_per_rts = im.number_or("arw_deg_per_rth", m.arw_rad_per_rts / kDegPerRootHour_radprts, 1e-7, 100.0) * kDegPerRootHour_radprts;
  m.accel_bias_sigma_mps2 = im.number_or("accel_bias_ug", m.accel_bias_sigma_mps2 / kMicroG_mps2, 1e-3, 1e6) * kMicroG_mps2;
  m.accel_bias_rw_mps2_per_rts = im.number_or("accel_bias_rw_ug_per_rth", m.accel_bias_rw_mps2_per_rts / kMicroG_mps2 * 60.0, 0.0, 1e5) * kMicroG_mps2 / 60.0;
  m.accel_bias_corr_time_s = im.number_or("accel_bias_corr_time_s", m.accel_bias_corr_time_s, 0.0, 1e8);
  m.gyro_bias_sigma_radps = im.number_or("gyro_bias_deg_per_h", m.gyro_bias_sigma_radps / kDegPerHour_radps, 1e-6, 1e4) * kDegPerHour_radps;
  m.gyro_bias_rw_radps_per_rts = im.number_or("gyro_bias_rw_deg_per_h_rth", m.gyro_bias_rw_radps_per_rts / kDegPerHourPerRootHour_radpsprts, 0.0, 1e4) * kDegPerHourPerRootHour_radpsprts;
  if (im.has("accel_thermal_residual")) m.accel_thermal_residual = im.number("accel_thermal_residual", 0.0, 1.0);
  if (im.has("accel_cross_coupling_arcsec"))
    m.accel_cross_coupling_sigma_rad = im.number("accel_cross_coupling_arcsec", 0.0, 3600.0) * kArcsec_rad;
  im.finish();
  return m;
}

/// One element of "reference": dg_mgal, or g_mgal converted to the disturbance.
ReferenceGravity reference_from_json(JsonObject& r) {
  ReferenceGravity g{};
  g.lat_deg = r.number("lat_deg", -90.0, 90.0);
  g.lon_deg = r.number("lon_deg", -360.0, 360.0);
  g.h_m = r.number("h_m", -1000.0, 10000.0);
  const bool has_dg = r.has("dg_mgal"), has_g = r.has("g_mgal");
  if (has_dg == has_g) r.fail("dg_mgal", "give exactly one of dg_mgal and g_mgal");
  if (has_dg) {
    g.dg_mgal = r.number("dg_mgal", -2000.0, 2000.0);
  } else {
    // Absolute gravity: disturbance = g − γ at the point (magnitudes; the
    // deflection changes the magnitude only at second order).
    const double g_mgal = r.number("g_mgal", 9.7e5, 9.9e5);
    // The down component of the normal gravity vector is |γ| (positive):
    // the disturbance is g − γ (DESIGN.md), at the point and its height.
    const double gamma_mps2 = earth::normal_gravity_ned(g.lat_deg * M_PI / 180.0, g.h_m).z();
    g.dg_mgal = g_mgal - gamma_mps2 / kMgal_mps2;
    if (!(std::abs(g.dg_mgal) <= 2000.0))
      r.fail("g_mgal", std::to_string(g_mgal) + " mGal is " + std::to_string(g.dg_mgal) +
                           " mGal from normal gravity at the position (more than 2000): a wrong value, height or position");
  }
  if (r.has("dgn_mgal")) g.dgn_mgal = r.number("dgn_mgal", -2000.0, 2000.0);
  if (r.has("dge_mgal")) g.dge_mgal = r.number("dge_mgal", -2000.0, 2000.0);
  r.finish();
  return g;
}

/// The "lines" object: the detector, the classification and the crew's plan.
void lines_from_json(JsonObject& l, ProcessingConfig& c, const std::string& base_dir) {
  auto& d = c.lines;
  d.min_speed_mps = l.number_or("min_speed_mps", d.min_speed_mps, 1.0, 500.0);
  d.max_track_rate_deg_s = l.number_or("max_track_rate_deg_s", d.max_track_rate_deg_s, 1e-3, 10.0);
  d.max_vertical_speed_mps = l.number_or("max_vertical_speed_mps", d.max_vertical_speed_mps, 0.01, 50.0);
  d.window_s = l.number_or("window_s", d.window_s, 1.0, 600.0);
  d.min_duration_s = l.number_or("min_duration_s", d.min_duration_s, 1.0, 86400.0);
  d.trim_s = l.number_or("trim_s", d.trim_s, 0.0, 3600.0);
  d.max_track_dev_deg = l.number_or("max_track_dev_deg", d.max_track_dev_deg, 0.1, 90.0);
  d.max_axis_dev_deg = l.number_or("max_axis_dev_deg", d.max_axis_dev_deg, 0.1, 44.0);
  d.max_height_drop_m = l.number_or("max_height_drop_m", d.max_height_drop_m, 0.0, 20000.0);
  d.min_length_fraction = l.number_or("min_length_fraction", d.min_length_fraction, 0.0, 1.0);
  d.max_gap_s = l.number_or("max_gap_s", d.max_gap_s, 0.0, 3600.0);
  auto& p = c.line_plan;
  p.max_cross_track_m = l.number_or("plan_max_cross_track_m", p.max_cross_track_m, 1.0, 1e5);
  p.max_heading_dev_deg = l.number_or("plan_max_heading_dev_deg", p.max_heading_dev_deg, 0.1, 89.0);
  p.min_coverage = l.number_or("plan_min_coverage", p.min_coverage, 0.0, 1.0);
  if (l.has("plan")) {
    const std::string given = l.string("plan");
    if (given.empty()) l.fail("plan", "empty: the path of a line plan (CSV or GeoJSON)");
    // Relative to the config file's directory (a config and its plan travel together).
    const std::filesystem::path path(given);
    p.path = (path.is_relative() && !base_dir.empty() ? std::filesystem::path(base_dir) / path : path)
                 .lexically_normal()
                 .string();
    try {
      p.plan = read_line_plan(p.path);
      check_line_plan_geometry(p.plan, p.max_cross_track_m);
    } catch (const InputError& e) {
      throw InputError(l.path_of("plan"), e.what());
    }
  }
}

}  // namespace

FilterImuModel filter_imu_model(const std::string& profile) {
  const ImuErrorSpec s = imu_profile(profile);
  FilterImuModel m;
  m.profile = profile;
  const double gm_a = s.accel.bias_instability.maxCoeff() * kGaussMarkovSigmaPerBiasInstability;
  const double gm_g = s.gyro.bias_instability.maxCoeff() * kGaussMarkovSigmaPerBiasInstability;
  // Floors keep the filter well-conditioned for the "ideal" profile (error-free
  // data): 0.1 µg/√Hz, 1e-5 °/√h, 1 µg and 1e-4 °/h a-priori biases,
  // 0.01 µg/√h and 1e-6 °/h/√h bias random walks.
  const bool ideal = s.ideal || profile == "ideal";
  m.vrw_mps_per_rts = std::max(s.accel.white_noise.maxCoeff(), 0.1 * kMicroG_mps2);
  m.arw_rad_per_rts = std::max(s.gyro.white_noise.maxCoeff(), 1e-5 * kDegPerRootHour_radprts);
  m.accel_bias_sigma_mps2 =
      ideal ? 1.0 * kMicroG_mps2
            : std::max(kAccelBiasPriorFloor_mps2, kBiasPriorPerTurnOnBias * s.accel.bias.cwiseAbs().maxCoeff());
  m.accel_bias_rw_mps2_per_rts =
      std::max(gm_as_random_walk(gm_a, s.accel.bias_corr_time_s) + s.accel.random_walk.maxCoeff(),
               0.01 * kMicroG_mps2 / 60.0);
  m.gyro_bias_sigma_radps =
      ideal ? 1e-4 * kDegPerHour_radps
            : std::max(kGyroBiasPriorFloor_radps, kBiasPriorPerTurnOnBias * s.gyro.bias.cwiseAbs().maxCoeff());
  m.gyro_bias_rw_radps_per_rts =
      std::max(gm_as_random_walk(gm_g, s.gyro.bias_corr_time_s) + s.gyro.random_walk.maxCoeff(),
               1e-6 * kDegPerHourPerRootHour_radpsprts);
  m.accel_bias_corr_time_s = s.accel.bias_instability.maxCoeff() > 0.0 ? s.accel.bias_corr_time_s : 0.0;
  m.accel_bias_vs_temp = s.accel.bias_vs_temp;
  double ss = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != j) ss += s.accel.misalignment_rad(i, j) * s.accel.misalignment_rad(i, j);
  m.accel_cross_coupling_class_rad = ideal ? 0.0 : std::sqrt(2.0 * ss / 6.0);
  return m;
}

void resolve_thermal_calibration(FilterImuModel& m, const ThermalBiasUncertainty& u) {
  if (!std::isnan(m.accel_thermal_residual) || u.empty()) return;
  m.accel_z_thermal_calibration = u;
  // A table holds the lab session's wander: the same sensor's model.
  set_lab_wander(m.accel_z_thermal_calibration, m.accel_bias_rw_mps2_per_rts * m.accel_bias_rw_mps2_per_rts,
                 m.accel_bias_corr_time_s);
}

void resolve_thermal_residual(FilterImuModel& m, bool thermally_calibrated) {
  if (std::isnan(m.accel_thermal_residual) && m.accel_z_thermal_calibration.empty())
    m.accel_thermal_residual = thermally_calibrated ? kThermalCalibrationResidual : 1.0;
}

double thermal_residual(const FilterImuModel& m) {
  return std::isnan(m.accel_thermal_residual) ? 1.0 : m.accel_thermal_residual;
}

void resolve_cross_coupling_sigma(FilterImuModel& m, double calibrated_sigma_rad) {
  if (std::isnan(m.accel_cross_coupling_sigma_rad))
    m.accel_cross_coupling_sigma_rad =
        std::isfinite(calibrated_sigma_rad) ? calibrated_sigma_rad : m.accel_cross_coupling_class_rad;
}

double cross_coupling_sigma_rad(const FilterImuModel& m) {
  return std::isnan(m.accel_cross_coupling_sigma_rad) ? m.accel_cross_coupling_class_rad
                                                      : m.accel_cross_coupling_sigma_rad;
}

SensorNoise filter_sensor_noise(const FilterImuModel& m) {
  SensorNoise sn;
  sn.vrw_mps_per_sqrts = m.vrw_mps_per_rts;
  sn.arw_rad_per_sqrts = m.arw_rad_per_rts;
  sn.accel_bias = {m.accel_bias_sigma_mps2, std::numeric_limits<double>::infinity(),
                   m.accel_bias_rw_mps2_per_rts};
  sn.gyro_bias = {m.gyro_bias_sigma_radps, std::numeric_limits<double>::infinity(),
                  m.gyro_bias_rw_radps_per_rts};
  return sn;
}

ProcessingConfig default_processing_config() {
  ProcessingConfig c;
  c.imu = filter_imu_model(c.imu.profile);
  return c;
}

ProcessingConfig processing_config_from_json(const nlohmann::json& j, const std::string& base_dir) {
  JsonObject o(j, "config");
  ProcessingConfig c = default_processing_config();
  c.lever_arm_m = o.numbers_or("lever_arm_m", c.lever_arm_m);
  for (double x : c.lever_arm_m)
    if (std::abs(x) > 50.0) o.fail("lever_arm_m", "components must be within ±50 m");
  if (o.has("imu")) c.imu = filter_imu_from_json(o.object("imu"), c.imu.profile);
  if (o.has("filter")) {
    JsonObject f = o.object("filter");
    c.filter_length_s = f.number_or("length_s", c.filter_length_s, 1.0, 3600.0);
    c.raw = f.boolean_or("raw", c.raw);
    f.finish();
  }
  if (o.has("reference"))
    for (JsonObject r : o.objects("reference")) c.reference.push_back(reference_from_json(r));
  c.reference_sigma_mgal = o.number_or("reference_sigma_mgal", c.reference_sigma_mgal, 1e-4, 1000.0);
  if (o.has("gravity")) {
    JsonObject g = o.object("gravity");
    c.gravity_sigma_mgal = positive3(g, "sigma_mgal", c.gravity_sigma_mgal);
    c.gravity_correlation_km = positive3(g, "correlation_km", c.gravity_correlation_km);
    c.gravity_near_ground_band_m = g.number_or("near_ground_band_m", c.gravity_near_ground_band_m, 0.0, 1e4);
    c.gravity_near_ground_correlation_km =
        g.number_or("near_ground_correlation_km", c.gravity_near_ground_correlation_km, 1e-3, 1e3);
    g.finish();
  }
  if (o.has("gnss")) {
    JsonObject g = o.object("gnss");
    c.gnss_sigma_pos_m = positive3(g, "sigma_pos_m", c.gnss_sigma_pos_m);
    c.gnss_sigma_vel_mps = positive3(g, "sigma_vel_mps", c.gnss_sigma_vel_mps);
    c.use_gnss_velocity = g.boolean_or("use_velocity", c.use_gnss_velocity);
    c.gate_chi2 = g.number_or("gate_chi2", c.gate_chi2, 1.0, 1e9);
    // A day either way covers any time-system mix-up (UTC, local time); more is a wrong file.
    c.gnss_time_offset_s = g.number_or("time_offset_s", c.gnss_time_offset_s, -86400.0, 86400.0);
    c.gnss_time_offset_check = g.boolean_or("time_offset_check", c.gnss_time_offset_check);
    c.gnss_csv = gnss_csv_layout_from_json(g);
    g.finish();
  }
  c.covariance_rate_hz = o.number_or("covariance_rate_hz", c.covariance_rate_hz, 0.5, 1000.0);
  c.store_interval_s = o.number_or("store_interval_s", c.store_interval_s, 0.0, 60.0);
  if (o.has("static")) {
    JsonObject s = o.object("static");
    c.static_max_speed_mps = s.number_or("max_speed_mps", c.static_max_speed_mps, 1e-4, 1.0);
    c.static_min_duration_s = s.number_or("min_duration_s", c.static_min_duration_s, 5.0, 86400.0);
    c.zupt_sigma_mps = s.number_or("zupt_sigma_mps", c.zupt_sigma_mps, 1e-6, 1.0);
    s.finish();
  }
  if (o.has("lines")) {
    JsonObject l = o.object("lines");
    lines_from_json(l, c, base_dir);
    l.finish();
  }
  c.drift_correction = o.boolean_or("drift_correction", c.drift_correction);
  c.tie_to_reference = o.boolean_or("tie_to_reference", c.tie_to_reference);
  c.hold_vertical_bias = o.boolean_or("hold_vertical_bias", c.hold_vertical_bias);
  if (o.has("output")) {
    JsonObject out = o.object("output");
    c.output_rate_hz = out.number_or("rate_hz", c.output_rate_hz, 0.01, 100.0);
    c.output_report_html = out.boolean_or("report_html", c.output_report_html);
    out.finish();
  }
  if (o.has("rtm")) {
    JsonObject r = o.object("rtm");
    c.rtm = rtm_config_from_json(r, base_dir);
  }
  o.finish();
  return c;
}

ProcessingConfig read_processing_config(const std::string& path) {
  const nlohmann::json j = read_json_file(path);
  try {
    return processing_config_from_json(j, std::filesystem::path(path).parent_path().string());
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

nlohmann::json to_json(const ProcessingConfig& c) {
  nlohmann::json refs = nlohmann::json::array();
  for (const auto& r : c.reference)
  {
    nlohmann::json x{{"lat_deg", r.lat_deg}, {"lon_deg", r.lon_deg}, {"h_m", r.h_m}, {"dg_mgal", r.dg_mgal}};
    if (std::isfinite(r.dgn_mgal)) x["dgn_mgal"] = r.dgn_mgal;
    if (std::isfinite(r.dge_mgal)) x["dge_mgal"] = r.dge_mgal;
    refs.push_back(x);
  }
  const auto& m = c.imu;
  const auto& l = c.lines;
  const auto& p = c.line_plan;
  nlohmann::json gnss{{"sigma_pos_m", c.gnss_sigma_pos_m}, {"sigma_vel_mps", c.gnss_sigma_vel_mps},
                      {"use_velocity", c.use_gnss_velocity}, {"gate_chi2", c.gate_chi2},
                      {"time_offset_s", c.gnss_time_offset_s}, {"time_offset_check", c.gnss_time_offset_check}};
  add_to_json(c.gnss_csv, gnss);
  nlohmann::json imu{{"profile", m.profile},
                     {"vrw_ug_per_rthz", m.vrw_mps_per_rts / kMicroG_mps2},
                     {"arw_deg_per_rth", m.arw_rad_per_rts / kDegPerRootHour_radprts},
                     {"accel_bias_ug", m.accel_bias_sigma_mps2 / kMicroG_mps2},
                     {"accel_bias_rw_ug_per_rth", m.accel_bias_rw_mps2_per_rts / kMicroG_mps2 * 60.0},
                     {"accel_bias_corr_time_s", m.accel_bias_corr_time_s},
                     {"gyro_bias_deg_per_h", m.gyro_bias_sigma_radps / kDegPerHour_radps},
                     {"gyro_bias_rw_deg_per_h_rth", m.gyro_bias_rw_radps_per_rts / kDegPerHourPerRootHour_radpsprts}};
  // Unresolved (NaN) stays absent, so that the echo reads back the same.
  if (std::isfinite(m.accel_thermal_residual)) imu["accel_thermal_residual"] = m.accel_thermal_residual;
  if (std::isfinite(m.accel_cross_coupling_sigma_rad))
    imu["accel_cross_coupling_arcsec"] = m.accel_cross_coupling_sigma_rad / kArcsec_rad;
  nlohmann::json j{{"lever_arm_m", c.lever_arm_m},
          {"imu", imu},
          {"filter", {{"length_s", c.filter_length_s}, {"raw", c.raw}}},
          {"reference", refs},
          {"reference_sigma_mgal", c.reference_sigma_mgal},
          {"gravity",
           {{"sigma_mgal", c.gravity_sigma_mgal},
            {"correlation_km", c.gravity_correlation_km},
            {"near_ground_band_m", c.gravity_near_ground_band_m},
            {"near_ground_correlation_km", c.gravity_near_ground_correlation_km}}},
          {"gnss", gnss},
          {"covariance_rate_hz", c.covariance_rate_hz},
          {"store_interval_s", c.store_interval_s},
          {"static",
           {{"max_speed_mps", c.static_max_speed_mps}, {"min_duration_s", c.static_min_duration_s},
            {"zupt_sigma_mps", c.zupt_sigma_mps}}},
          {"lines",
           {{"min_speed_mps", l.min_speed_mps}, {"max_track_rate_deg_s", l.max_track_rate_deg_s},
            {"max_vertical_speed_mps", l.max_vertical_speed_mps}, {"window_s", l.window_s},
            {"min_duration_s", l.min_duration_s}, {"trim_s", l.trim_s},
            {"max_track_dev_deg", l.max_track_dev_deg}, {"max_axis_dev_deg", l.max_axis_dev_deg},
            {"max_height_drop_m", l.max_height_drop_m}, {"min_length_fraction", l.min_length_fraction},
            {"max_gap_s", l.max_gap_s}, {"plan_max_cross_track_m", p.max_cross_track_m},
            {"plan_max_heading_dev_deg", p.max_heading_dev_deg}, {"plan_min_coverage", p.min_coverage}}},
          {"drift_correction", c.drift_correction},
          {"tie_to_reference", c.tie_to_reference},
          {"hold_vertical_bias", c.hold_vertical_bias},
          {"output", {{"rate_hz", c.output_rate_hz}, {"report_html", c.output_report_html}}}};
  if (!p.path.empty()) j["lines"]["plan"] = p.path;
  if (!c.rtm.dem.empty()) j["rtm"] = to_json(c.rtm);
  return j;
}

}  // namespace strapgrav
