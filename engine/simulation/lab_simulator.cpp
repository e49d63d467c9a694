// Laboratory calibration session simulator (see lab_simulator.hpp).
//
// poses.csv: engine/calibration/pose_log.hpp.

#include "engine/simulation/lab_simulator.hpp"
#include "engine/core/units.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include "engine/formats/csv.hpp"
#include "engine/earth/earth.hpp"
#include "engine/formats/series_io.hpp"

namespace strapgrav {

namespace {

constexpr double kTwoPi = 2.0 * M_PI;
constexpr double kSecondsPerMinute = 60.0;
/// Samples between progress reports.
constexpr long kProgressEvery = 1L << 16;

/// 5-point Gauss–Legendre nodes and weights on [−1, 1] (Abramowitz & Stegun, Table 25.4).
constexpr double kGaussNodes[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                   0.5384693101056831, 0.9061798459386640};
constexpr double kGaussWeights[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                     0.4786286704993665, 0.2369268850561891};

const std::vector<std::string> kPoseSets{"level", "faces", "edges", "corners", "26", "grid", "custom"};
constexpr const char* kAxisNames[3] = {"x", "y", "z"};
/// Order of the six quadratic products (xx, yy, zz, xy, xz, yz).
constexpr int kQuadPairs[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};

Eigen::Matrix3d rot_x(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d m;
  m << 1, 0, 0, 0, c, -s, 0, s, c;
  return m;
}
Eigen::Matrix3d rot_y(double b) {
  const double c = std::cos(b), s = std::sin(b);
  Eigen::Matrix3d m;
  m << c, 0, s, 0, 1, 0, -s, 0, c;
  return m;
}
Eigen::Matrix3d rot_z(double z) {
  const double c = std::cos(z), s = std::sin(z);
  Eigen::Matrix3d m;
  m << c, -s, 0, s, c, 0, 0, 0, 1;
  return m;
}

/// x shifted by a multiple of 2π to the value nearest `ref`.
double nearest_equivalent(double x, double ref) {
  return x + kTwoPi * std::round((ref - x) / kTwoPi);
}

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

/// Signed axis label of a down direction, e.g. "down:+x-y".
std::string down_label(const Eigen::Vector3d& d) {
  std::string s = "down:";
  for (int i = 0; i < 3; ++i)
    if (std::abs(d[i]) > 1e-9) s += std::string(d[i] > 0 ? "+" : "-") + kAxisNames[i];
  return s;
}

std::string number_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

LabPose pose_for_down(const std::string& set, const Eigen::Vector3d& d) {
  const auto ab = table_angles_for_down(d.normalized());
  return {set, down_label(d), ab[0], ab[1]};
}

}  // namespace

// ----------------------------------------------------------------------------

LabErrorExtension lab_error_extension_from_json(JsonObject& g) {
  LabErrorExtension e;
  if (g.has("quadratic_ug_per_g2")) {
    JsonObject q = g.object("quadratic_ug_per_g2");
    for (std::size_t i = 0; i < 3; ++i) {
      if (!q.has(kAxisNames[i])) continue;
      const std::vector<double> v = q.numbers(kAxisNames[i], 6);
      for (std::size_t p = 0; p < 6; ++p)
        e.quadratic_per_mps2[i][p] = v[p] * kMicroG_mps2 / (kG0_mps2 * kG0_mps2);
    }
    q.finish();
  }
  g.finish();
  return e;
}

nlohmann::json to_json(const LabErrorExtension& e) {
  nlohmann::json quad = nlohmann::json::object();
  for (std::size_t i = 0; i < 3; ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (double q : e.quadratic_per_mps2[i]) row.push_back(q * kG0_mps2 * kG0_mps2 / kMicroG_mps2);
    quad[kAxisNames[i]] = row;
  }
  return {{"quadratic_ug_per_g2", quad}};
}

bool LabErrorExtension::empty() const {
  for (const auto& row : quadratic_per_mps2)
    for (double q : row)
      if (q != 0.0) return false;
  return true;
}

Eigen::Vector3d LabErrorExtension::accel_error_mps2(const Eigen::Vector3d& f) const {
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) {
    const auto& q = quadratic_per_mps2[static_cast<std::size_t>(i)];
    double acc = 0.0;
    for (std::size_t p = 0; p < 6; ++p) acc += q[p] * f[kQuadPairs[p][0]] * f[kQuadPairs[p][1]];
    e[i] = acc;
  }
  return e;
}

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

  // Sensor errors: the flight simulator's model (engine/imu_error_model.hpp):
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

// ----------------------------------------------------------------------------

Eigen::Vector3d table_down_direction(double a, double b) {
  return {-std::sin(b) * std::cos(a), std::sin(a), std::cos(b) * std::cos(a)};
}

Eigen::Matrix3d table_attitude(double azimuth_rad, double a, double b) {
  return rot_z(azimuth_rad) * rot_x(a) * rot_y(b);
}

std::array<double, 2> table_angles_for_down(const Eigen::Vector3d& d) {
  const double a = std::asin(std::clamp(d.y(), -1.0, 1.0));
  const double b = (std::abs(d.x()) < 1e-15 && std::abs(d.z()) < 1e-15) ? 0.0 : std::atan2(-d.x(), d.z());
  return {a, b};
}

std::vector<LabPose> lab_pose_sequence(const PoseSequenceSpec& p) {
  std::vector<LabPose> out;
  auto faces = [&] {
    for (int i = 0; i < 3; ++i)
      for (double sgn : {1.0, -1.0}) {
        Eigen::Vector3d d = Eigen::Vector3d::Zero();
        d[i] = sgn;
        out.push_back(pose_for_down("faces", d));
      }
  };
  auto edges = [&] {
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j)
        for (double si : {1.0, -1.0})
          for (double sj : {1.0, -1.0}) {
            Eigen::Vector3d d = Eigen::Vector3d::Zero();
            d[i] = si;
            d[j] = sj;
            out.push_back(pose_for_down("edges", d));
          }
  };
  auto corners = [&] {
    for (double sx : {1.0, -1.0})
      for (double sy : {1.0, -1.0})
        for (double sz : {1.0, -1.0}) out.push_back(pose_for_down("corners", Eigen::Vector3d(sx, sy, sz)));
  };
  for (const std::string& set : p.sets) {
    if (set == "level") {
      out.push_back({"level", "upright", 0.0, 0.0});
      out.push_back({"level", "upright-turned", M_PI, M_PI});
      out.push_back({"level", "inverted-about-outer", M_PI, 0.0});
      out.push_back({"level", "inverted-about-inner", 0.0, M_PI});
    } else if (set == "faces") {
      faces();
    } else if (set == "edges") {
      edges();
    } else if (set == "corners") {
      corners();
    } else if (set == "26") {
      faces();
      edges();
      corners();
    } else if (set == "grid") {
      for (std::size_t j = 0; j < p.grid_pitch_deg.size(); ++j) {
        const double pitch = p.grid_pitch_deg[j] * kDeg_rad;
        for (std::size_t i = 0; i < p.grid_roll_deg.size(); ++i) {
          const std::size_t ii = (j % 2 == 0) ? i : p.grid_roll_deg.size() - 1 - i;  // serpentine
          const double roll = p.grid_roll_deg[ii] * kDeg_rad;
          const Eigen::Vector3d d(-std::sin(pitch), std::sin(roll) * std::cos(pitch),
                                  std::cos(roll) * std::cos(pitch));
          const auto ab = table_angles_for_down(d);
          out.push_back({"grid", "r=" + number_label(p.grid_roll_deg[ii]) + ";p=" + number_label(p.grid_pitch_deg[j]),
                         ab[0], ab[1]});
        }
      }
    } else if (set == "custom") {
      for (const auto& c : p.custom_poses_deg)
        out.push_back({"custom", "o=" + number_label(c[0]) + ";i=" + number_label(c[1]), c[0] * kDeg_rad, c[1] * kDeg_rad});
    } else {
      throw InputError("lab.poses.sets: unknown pose set \"" + set + "\"");
    }
  }
  return out;
}

// ----------------------------------------------------------------------------

LabSimulation::LabSimulation(const LabScenario& s) : s_(s) {
  if (!(s_.rate_hz >= 1.0 && s_.rate_hz <= 1000.0)) throw InputError("lab.rate_hz: must be within 1 ... 1000");
  if (s_.oven.temperatures_c.empty()) throw InputError("lab.oven.temperatures_c: at least one set point");
  if (!(s_.poses.hold_s > 0.0)) throw InputError("lab.poses.hold_s: must be > 0");
  if (s_.poses.repetitions < 1) throw InputError("lab.poses.repetitions: must be >= 1");
  if (!(s_.table.max_rate_deg_per_s > 0.0)) throw InputError("lab.table.max_rate_deg_per_s: must be > 0");
  dt_s_ = 1.0 / s_.rate_hz;
  azimuth_rad_ = s_.table.azimuth_deg * kDeg_rad;
  const double g = s_.gravity_mps2();
  const double xi = s_.site.xi_arcsec * kArcsec_rad, eta = s_.site.eta_arcsec * kArcsec_rad;
  g_n_ = g * Eigen::Vector3d(-xi, -eta, 1.0) / std::sqrt(1.0 + xi * xi + eta * eta);
  w_ie_n_ = earth::earth_rate_ned(s_.site.lat_deg * kDeg_rad);
  plan();
}

void LabSimulation::add_oven_piece(double t0_s, double t1_s, double target_c) {
  // Closes the current (last) piece at t0_s and starts a ramp to target_c
  // ending at t1_s (t1_s == t0_s: a step), followed by a constant piece.
  OvenPiece& last = oven_.back();
  const double oven_at = last.oven0_c + last.rate_c_per_s * (t0_s - last.t0_s);
  const double sensor_now = sensor_at(last, t0_s);
  last.t1_s = t0_s;
  if (t1_s > t0_s) {
    oven_.push_back({t0_s, t1_s, oven_at, (target_c - oven_at) / (t1_s - t0_s), sensor_now});
    const OvenPiece& ramp = oven_.back();
    const double sensor_end = sensor_at(ramp, t1_s);
    oven_.push_back({t1_s, std::numeric_limits<double>::infinity(), target_c, 0.0, sensor_end});
  } else {
    oven_.push_back({t0_s, std::numeric_limits<double>::infinity(), target_c, 0.0, sensor_now});
  }
}

double LabSimulation::sensor_at(const OvenPiece& p, double t) const {
  const double u = t - p.t0_s;
  const double a = p.oven0_c, r = p.rate_c_per_s;
  const double tau = s_.oven.sensor_lag_s;
  if (!(tau > 0.0)) return a + r * u;
  // dT/dt = (a + r·u − T)/τ: T = a + r·u − rτ + (T0 − a + rτ)·e^{−u/τ}.
  return a + r * u - r * tau + (p.sensor0_c - a + r * tau) * std::exp(-u / tau);
}

double LabSimulation::oven_temperature_c(double t) const {
  auto it = std::upper_bound(oven_.begin(), oven_.end(), t,
                             [](double x, const OvenPiece& p) { return x < p.t0_s; });
  const OvenPiece& p = (it == oven_.begin()) ? oven_.front() : *(it - 1);
  return p.oven0_c + p.rate_c_per_s * (t - p.t0_s);
}

double LabSimulation::sensor_temperature_c(double t) const {
  auto it = std::upper_bound(oven_.begin(), oven_.end(), t,
                             [](double x, const OvenPiece& p) { return x < p.t0_s; });
  const OvenPiece& p = (it == oven_.begin()) ? oven_.front() : *(it - 1);
  return sensor_at(p, t);
}

void LabSimulation::add_move(long& k, double& a, double& b, double a1, double b1) {
  a1 = nearest_equivalent(a1, a);
  b1 = nearest_equivalent(b1, b);
  const double delta = std::max(std::abs(a1 - a), std::abs(b1 - b));
  if (delta < 1e-12) return;
  const double t_s = std::max(delta * kMinimumJerkPeakRate / (s_.table.max_rate_deg_per_s * kDeg_rad), s_.table.min_move_s);
  const long n = std::max(1L, static_cast<long>(std::ceil(t_s / dt_s_ - 1e-9)));
  Segment seg;
  seg.k0 = k;
  seg.k1 = k + n;
  seg.move = true;
  seg.a0 = a;
  seg.b0 = b;
  seg.a1 = a1;
  seg.b1 = b1;
  segments_.push_back(seg);
  k += n;
  a = a1;
  b = b1;
}

void LabSimulation::add_hold(long& k, const LabPose& p, double a, double b, long n, int temp_index,
                             int rep) {
  LabHold h;
  h.index = static_cast<int>(holds_.size());
  h.pose = p;
  h.pose.outer_rad = a;  // unwrapped angles as commanded
  h.pose.inner_rad = b;
  h.temp_index = temp_index;
  h.repetition = rep;
  h.t_start_s = s_.start_gps_s + static_cast<double>(k) * dt_s_;
  h.t_end_s = s_.start_gps_s + static_cast<double>(k + n) * dt_s_;
  h.oven_c = s_.oven.temperatures_c[static_cast<std::size_t>(temp_index)];
  const Eigen::Matrix3d c_nb = table_attitude(azimuth_rad_, a, b);
  h.euler_rad = earth::quaternion_to_euler(Eigen::Quaterniond(c_nb));
  h.f_true_mps2 = c_nb.transpose() * (-g_n_);
  h.w_true_radps = c_nb.transpose() * w_ie_n_;
  holds_.push_back(h);
  Segment seg;
  seg.k0 = k;
  seg.k1 = k + n;
  seg.a0 = seg.a1 = a;
  seg.b0 = seg.b1 = b;
  seg.hold = h.index;
  segments_.push_back(seg);
  k += n;
}

void LabSimulation::plan() {
  const std::vector<LabPose> seq = lab_pose_sequence(s_.poses);
  if (seq.empty()) throw InputError("lab.poses: the pose sequence is empty");
  const double initial = std::isfinite(s_.oven.initial_c) ? s_.oven.initial_c : s_.oven.temperatures_c.front();
  oven_.push_back({0.0, std::numeric_limits<double>::infinity(), initial, 0.0, initial});
  const long n_hold = std::max(1L, std::lround(s_.poses.hold_s / dt_s_));
  long k = 0;
  double a = 0.0, b = 0.0;
  double oven_now = initial;
  const LabPose home{"settle", "home", 0.0, 0.0};
  for (std::size_t ti = 0; ti < s_.oven.temperatures_c.size(); ++ti) {
    const double target = s_.oven.temperatures_c[ti];
    add_move(k, a, b, 0.0, 0.0);
    const double t0 = static_cast<double>(k) * dt_s_;
    const double ramp_s = (s_.oven.ramp_c_per_min > 0.0)
                              ? std::abs(target - oven_now) / s_.oven.ramp_c_per_min * kSecondsPerMinute
                              : 0.0;
    add_oven_piece(t0, t0 + ramp_s, target);
    oven_now = target;
    const long n_settle = std::lround((s_.oven.settle_s + ramp_s) / dt_s_);
    if (n_settle > 0) add_hold(k, home, a, b, n_settle, static_cast<int>(ti), -1);
    for (int rep = 0; rep < s_.poses.repetitions; ++rep)
      for (const LabPose& p : seq) {
        add_move(k, a, b, p.outer_rad, p.inner_rad);
        add_hold(k, p, a, b, n_hold, static_cast<int>(ti), rep);
      }
  }
  samples_ = k;
  for (LabHold& h : holds_) {
    h.sensor_start_c = sensor_temperature_c(h.t_start_s - s_.start_gps_s);
    h.sensor_end_c = sensor_temperature_c(h.t_end_s - s_.start_gps_s);
  }
}

void LabSimulation::run(LabSink& sink, const std::function<void(double)>& progress) const {
  ImuErrorGenerator gen(s_.imu, dt_s_, s_.seed);
  const bool ext = !s_.lab_errors.empty();
  const Eigen::Matrix3d rz_t = rot_z(azimuth_rad_).transpose();
  const Eigen::Vector3d minus_g_t = rz_t * (-g_n_);   // R_z^T (−g^n)
  const Eigen::Vector3d w_ie_t = rz_t * w_ie_n_;      // R_z^T ω_ie^n
  std::size_t piece = 0;
  ImuSample truth;
  const double inv_total = samples_ > 0 ? 1.0 / static_cast<double>(samples_) : 0.0;
  for (const Segment& seg : segments_) {
    Eigen::Vector3d f_hold = Eigen::Vector3d::Zero(), w_hold = Eigen::Vector3d::Zero();
    if (!seg.move) {
      f_hold = holds_[static_cast<std::size_t>(seg.hold)].f_true_mps2;
      w_hold = holds_[static_cast<std::size_t>(seg.hold)].w_true_radps;
    }
    const double move_t = static_cast<double>(seg.k1 - seg.k0) * dt_s_;
    const double da = seg.a1 - seg.a0, db = seg.b1 - seg.b0;
    for (long k = seg.k0; k < seg.k1; ++k) {
      const double t_rel = static_cast<double>(k + 1) * dt_s_;
      truth.time_s = s_.start_gps_s + t_rel;
      if (!seg.move) {
        truth.dv_mps = f_hold * dt_s_;
        truth.dtheta_rad = w_hold * dt_s_;
      } else {
        // Exact increments: 5-point Gauss–Legendre over (t_k, t_k+1] of the
        // minimum-jerk profile.
        Eigen::Vector3d dv = Eigen::Vector3d::Zero(), dth = Eigen::Vector3d::Zero();
        const double tau0 = static_cast<double>(k - seg.k0) * dt_s_;
        for (int q = 0; q < 5; ++q) {
          const double tau = tau0 + 0.5 * dt_s_ * (1.0 + kGaussNodes[q]);
          const double u = tau / move_t;
          const double s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
          const double sd = 30.0 * u * u * (1.0 - u) * (1.0 - u) / move_t;
          const double a = seg.a0 + da * s, b = seg.b0 + db * s;
          const double adot = da * sd, bdot = db * sd;
          const Eigen::Matrix3d c_bt = (rot_x(a) * rot_y(b)).transpose();  // C_b^n = R_z·this
          const Eigen::Vector3d f = c_bt * minus_g_t;
          const Eigen::Vector3d w = Eigen::Vector3d(adot * std::cos(b), bdot, adot * std::sin(b)) + c_bt * w_ie_t;
          const double wq = 0.5 * dt_s_ * kGaussWeights[q];
          dv += wq * f;
          dth += wq * w;
        }
        truth.dv_mps = dv;
        truth.dtheta_rad = dth;
      }
      while (piece + 1 < oven_.size() && t_rel >= oven_[piece + 1].t0_s) ++piece;
      const double temp = sensor_at(oven_[piece], t_rel);
      ImuSample meas = gen.apply(truth, temp);
      if (ext && !s_.imu.ideal)
        meas.dv_mps += s_.lab_errors.accel_error_mps2(truth.dv_mps / dt_s_) * dt_s_;
      sink.imu(meas);
      if (progress && (k % kProgressEvery) == 0) progress(static_cast<double>(k) * inv_total);
    }
  }
  if (progress) progress(1.0);
}

nlohmann::json LabSimulation::summary() const {
  std::size_t settle = 0;
  for (const LabHold& h : holds_) settle += (h.pose.set == "settle") ? 1 : 0;
  return {{"samples", samples_},
          {"duration_s", duration_s()},
          {"duration_h", duration_s() / 3600.0},
          {"holds", holds_.size()},
          {"pose_holds", holds_.size() - settle},
          {"settle_holds", settle},
          {"gravity_mps2", s_.gravity_mps2()},
          {"gravity_ned_mps2", {g_n_.x(), g_n_.y(), g_n_.z()}},
          {"earth_rate_ned_radps", {w_ie_n_.x(), w_ie_n_.y(), w_ie_n_.z()}}};
}

// ----------------------------------------------------------------------------

namespace {
/// Streams samples into imu.csv.
class CsvLabSink final : public LabSink {
 public:
  explicit CsvLabSink(const std::string& path) : w_(path, true) {}
  void imu(const ImuSample& s) override { w_.write(s); }
  void close() { w_.close(); }

 private:
  ImuCsvWriter w_;
};
}  // namespace

void simulate_lab_to_directory(const LabSimulation& sim, const std::string& dir,
                               const std::function<void(double)>& progress) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create directory: " + ec.message());
  const std::filesystem::path d(dir);
  {
    CsvLabSink sink((d / "imu.csv").string());
    sim.run(sink, progress);
    sink.close();
  }
  write_lab_poses_csv(sim.holds(), (d / "poses.csv").string());
  nlohmann::json j = to_json(sim.scenario());
  j["summary"] = sim.summary();
  std::ofstream out(d / "lab.json");
  out << j.dump(2) << "\n";
  if (!out) throw InputError((d / "lab.json").string() + ": write failed");
}

StaticIntervalDetector run_static_detector(const LabSimulation& sim, StaticDetectionOptions o) {
  struct Feed final : LabSink {
    StaticIntervalDetector& det;
    explicit Feed(StaticIntervalDetector& d) : det(d) {}
    void imu(const ImuSample& s) override { det.add(s); }
  };
  StaticIntervalDetector det(o);
  Feed feed(det);
  sim.run(feed);
  det.finish();
  return det;
}

}  // namespace strapgrav
