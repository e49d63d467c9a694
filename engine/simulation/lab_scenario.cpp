// Laboratory session specification and its JSON (see lab_scenario.hpp).
#include "engine/simulation/lab_scenario.hpp"

#include <algorithm>
#include <cmath>

#include "engine/earth/earth.hpp"
#include "engine/formats/json_reader.hpp"

namespace strapgrav {

namespace {

const std::vector<std::string> kPoseSets{"level", "faces", "edges", "corners", "26", "grid", "custom"};

/// A list of numbers, or {"from": a, "to": b, "step": s} (inclusive).
std::vector<double> list_or_range(JsonObject& o, const std::string& key) {
  const nlohmann::json* v = o.raw(key);
  if (v == nullptr) return {};
  if (v->is_array()) return o.number_list(key);
  JsonObject r(*v, o.path_of(key));
  const double from = r.number("from", -360.0, 360.0);
  const double to = r.number("to", -360.0, 360.0);
  const double step = r.number("step", 1e-6, 360.0);
  r.finish();
  if (to < from) r.fail("to", "must be >= from");
  std::vector<double> out;
  const auto n = static_cast<long>(std::floor((to - from) / step + 1e-9));
  for (long i = 0; i <= n; ++i) out.push_back(from + static_cast<double>(i) * step);
  return out;
}

}  // namespace

double LabScenario::gravity_mps2() const {
  if (std::isfinite(site.gravity_mps2)) return site.gravity_mps2;
  return earth::normal_gravity_ned(site.lat_deg * kDeg_rad, site.h_m).norm();
}

// ----------------------------------------------------------------------------

LabScenario lab_scenario_from_json(const nlohmann::json& j) {
  JsonObject o(j, "lab");
  LabScenario s;
  s.name = o.string_or("name", s.name);
  s.serial = o.string_or("serial", s.serial);
  s.seed = static_cast<unsigned>(o.integer_or("seed", s.seed, 0, 4294967295L));
  s.start_gps_s = o.number_or("start_gps_s", s.start_gps_s, 0.0, 1e10);
  s.rate_hz = o.number_or("rate_hz", s.rate_hz, 1.0, 1000.0);
  if (o.has("site")) {
    JsonObject g = o.object("site");
    s.site.lat_deg = g.number_or("lat_deg", s.site.lat_deg, -90.0, 90.0);
    s.site.lon_deg = g.number_or("lon_deg", s.site.lon_deg, -360.0, 360.0);
    s.site.h_m = g.number_or("h_m", s.site.h_m, -1000.0, 10000.0);
    if (g.has("gravity_mps2")) s.site.gravity_mps2 = g.number("gravity_mps2", 9.7, 9.9);
    s.site.xi_arcsec = g.number_or("xi_arcsec", s.site.xi_arcsec, -300.0, 300.0);
    s.site.eta_arcsec = g.number_or("eta_arcsec", s.site.eta_arcsec, -300.0, 300.0);
    g.finish();
  }
  if (o.has("table")) {
    JsonObject g = o.object("table");
    s.table.azimuth_deg = g.number_or("azimuth_deg", s.table.azimuth_deg, -360.0, 360.0);
    s.table.max_rate_deg_per_s = g.number_or("max_rate_deg_per_s", s.table.max_rate_deg_per_s, 0.1, 1000.0);
    s.table.min_move_s = g.number_or("min_move_s", s.table.min_move_s, 0.0, 600.0);
    g.finish();
  }
  if (o.has("oven")) {
    JsonObject g = o.object("oven");
    if (g.has("temperatures_c")) s.oven.temperatures_c = g.number_list("temperatures_c", 1);
    for (double t : s.oven.temperatures_c)
      if (t < -60.0 || t > 120.0) g.fail("temperatures_c", "set points must be within -60 ... 120 °C");
    if (g.has("initial_c")) s.oven.initial_c = g.number("initial_c", -60.0, 120.0);
    s.oven.settle_s = g.number_or("settle_s", s.oven.settle_s, 0.0, 1e6);
    s.oven.sensor_lag_s = g.number_or("sensor_lag_s", s.oven.sensor_lag_s, 0.0, 1e6);
    s.oven.ramp_c_per_min = g.number_or("ramp_c_per_min", s.oven.ramp_c_per_min, 0.0, 100.0);
    g.finish();
  }
  if (o.has("poses")) {
    JsonObject g = o.object("poses");
    if (const nlohmann::json* v = g.raw("sets")) {
      if (!v->is_array() || v->empty()) g.fail("sets", "expected a non-empty array of set names");
      s.poses.sets.clear();
      for (std::size_t i = 0; i < v->size(); ++i) {
        const auto& e = (*v)[i];
        const std::string k = "sets[" + std::to_string(i) + "]";
        if (!e.is_string()) g.fail(k, "expected a string");
        const std::string name = e.get<std::string>();
        if (std::find(kPoseSets.begin(), kPoseSets.end(), name) == kPoseSets.end())
          g.fail(k, "unknown pose set \"" + name + "\" (known: level, faces, edges, corners, 26, grid, custom)");
        s.poses.sets.push_back(name);
      }
    }
    s.poses.hold_s = g.number_or("hold_s", s.poses.hold_s, 0.01, 1e6);
    s.poses.repetitions = static_cast<int>(g.integer_or("repetitions", s.poses.repetitions, 1, 1000));
    s.poses.grid_roll_deg = list_or_range(g, "grid_roll_deg");
    s.poses.grid_pitch_deg = list_or_range(g, "grid_pitch_deg");
    for (double p : s.poses.grid_pitch_deg)
      if (std::abs(p) >= 90.0) g.fail("grid_pitch_deg", "pitch must be within (-90, 90) degrees");
    if (const nlohmann::json* v = g.raw("custom_poses_deg")) {
      if (!v->is_array()) g.fail("custom_poses_deg", "expected an array of [outer, inner] pairs");
      for (std::size_t i = 0; i < v->size(); ++i) {
        const auto& e = (*v)[i];
        if (!e.is_array() || e.size() != 2 || !e[0].is_number() || !e[1].is_number())
          g.fail("custom_poses_deg[" + std::to_string(i) + "]", "expected [outer_deg, inner_deg]");
        s.poses.custom_poses_deg.push_back({e[0].get<double>(), e[1].get<double>()});
      }
    }
    const auto uses = [&](const char* set) {
      return std::find(s.poses.sets.begin(), s.poses.sets.end(), set) != s.poses.sets.end();
    };
    if (uses("grid") && (s.poses.grid_roll_deg.empty() || s.poses.grid_pitch_deg.empty()))
      g.fail("grid_roll_deg", "the grid set needs grid_roll_deg and grid_pitch_deg");
    if (uses("custom") && s.poses.custom_poses_deg.empty())
      g.fail("custom_poses_deg", "the custom set needs custom_poses_deg");
    g.finish();
  }
  if (o.has("imu")) {
    JsonObject g = o.object("imu");
    s.imu = imu_error_spec_from_json(g);
  }
  if (o.has("lab_errors")) {
    JsonObject g = o.object("lab_errors");
    s.lab_errors = lab_error_extension_from_json(g);
  }
  (void)o.raw("summary");  // written by simulate-lab, ignored on input
  o.finish();
  return s;
}

LabScenario read_lab_scenario_file(const std::string& path) {
  const nlohmann::json j = read_json_file(path);
  try {
    return lab_scenario_from_json(j);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

nlohmann::json to_json(const LabScenario& s) {
  nlohmann::json custom = nlohmann::json::array();
  for (const auto& c : s.poses.custom_poses_deg) custom.push_back({c[0], c[1]});
  nlohmann::json oven = {{"temperatures_c", s.oven.temperatures_c},
                         {"settle_s", s.oven.settle_s},
                         {"sensor_lag_s", s.oven.sensor_lag_s},
                         {"ramp_c_per_min", s.oven.ramp_c_per_min}};
  oven["initial_c"] = std::isfinite(s.oven.initial_c) ? s.oven.initial_c : s.oven.temperatures_c.front();
  return {{"name", s.name},
          {"serial", s.serial},
          {"seed", s.seed},
          {"start_gps_s", s.start_gps_s},
          {"rate_hz", s.rate_hz},
          {"site",
           {{"lat_deg", s.site.lat_deg},
            {"lon_deg", s.site.lon_deg},
            {"h_m", s.site.h_m},
            {"gravity_mps2", s.gravity_mps2()},
            {"xi_arcsec", s.site.xi_arcsec},
            {"eta_arcsec", s.site.eta_arcsec}}},
          {"table",
           {{"azimuth_deg", s.table.azimuth_deg},
            {"max_rate_deg_per_s", s.table.max_rate_deg_per_s},
            {"min_move_s", s.table.min_move_s}}},
          {"oven", oven},
          {"poses",
           {{"sets", s.poses.sets},
            {"hold_s", s.poses.hold_s},
            {"repetitions", s.poses.repetitions},
            {"grid_roll_deg", s.poses.grid_roll_deg},
            {"grid_pitch_deg", s.poses.grid_pitch_deg},
            {"custom_poses_deg", custom}}},
          {"imu", to_json(s.imu)},
          {"lab_errors", to_json(s.lab_errors)}};
}

const std::string& lab_scenario_example_text() {
  static const std::string text = R"JSON({
  // strapgrav laboratory calibration session (simulate-lab). Every key is
  // optional; the values shown are the defaults unless noted. Unknown keys
  // are errors. Output: imu.csv (with temp_c), poses.csv (the table log:
  // one row per static hold with its times, table angles, roll/pitch/yaw and
  // the true f and omega) and lab.json (this scenario, complete, + summary).
  "name": "lab session",
  "serial": "SIM-0001",          // IMU serial number, copied into calibration documents
  "seed": 1,                     // seed of the sensor noise
  "start_gps_s": 1047000000,     // GPS seconds of the session start
  "rate_hz": 100,                // 1 ... 1000 Hz (10 Hz is plenty for a 64-hour session)

  "site": {
    "lat_deg": 52.3867, "lon_deg": 9.7125, "h_m": 60.0,
    "gravity_mps2": 9.81274,     // local scalar gravity (default: WGS84 normal gravity at the site)
    "xi_arcsec": 0.0,            // deflection of the vertical, north-south (astronomic minus geodetic latitude)
    "eta_arcsec": 0.0            // deflection of the vertical, east-west
  },

  // 2-axis table: outer axis horizontal at azimuth_deg, inner axis on it;
  // moves follow a minimum-jerk profile at up to max_rate_deg_per_s.
  "table": { "azimuth_deg": 0.0, "max_rate_deg_per_s": 20.0, "min_move_s": 2.0 },

  // At each set point: step (or ramp) the oven, hold the home pose (level)
  // for settle_s, then run the pose sequence `repetitions` times. The sensor
  // follows the oven air with a first-order lag.
  "oven": {
    "temperatures_c": [20.0],    // e.g. [10, 20, 30, 40] for a thermal BSC session
    "initial_c": 20.0,           // start temperature (default: the first set point)
    "settle_s": 10800.0,         // 3 h after each change
    "sensor_lag_s": 1800.0,      // sensor time constant
    "ramp_c_per_min": 0.0        // 0 = step
  },

  "poses": {
    // Sets, in order: "level" (4 horizontal poses: upright, turned 180 deg,
    // upside down about either axis - for the deflection adjustment),
    // "faces" (6), "edges" (12), "corners" (8), "26" (faces+edges+corners),
    // "grid" (grid_roll_deg x grid_pitch_deg, serpentine), "custom".
    "sets": ["26"],
    "hold_s": 60.0,              // static time per pose
    "repetitions": 1,            // runs of the sequence per temperature
    "grid_roll_deg": [],         // a list, or {"from": -45, "to": 45, "step": 5}
    "grid_pitch_deg": [],        // a list, or {"from": -15, "to": 15, "step": 6}
    "custom_poses_deg": []       // [[outer_deg, inner_deg], ...]
  },

  // Sensor errors: the flight simulator's model (engine/sensors/imu_error_spec.hpp):
  // a profile with overrides, including bias_vs_temp / scale_vs_temp_ppm
  // polynomials or tables (temperature-nonlinear) and scale_negative_ppm.
  "imu": { "profile": "navigation-grade" },

  // Lab-only: quadratic response of each accelerometer (pose-dependent
  // cross-coupling), d f_i = sum q_i,jk f_j f_k; six coefficients per axis,
  // products [xx, yy, zz, xy, xz, yz], in micro-g per g^2.
  "lab_errors": {
    "quadratic_ug_per_g2": { "x": [0, 0, 0, 0, 0, 0], "y": [0, 0, 0, 0, 0, 0], "z": [0, 0, 0, 0, 0, 0] }
  }
}
)JSON";
  return text;
}

}  // namespace strapgrav
