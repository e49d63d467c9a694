#include "engine/simulation/scenario.hpp"

#include "engine/formats/json_reader.hpp"

namespace strapgrav {

namespace {

AirportSpec airport_from(JsonObject o) {
  AirportSpec a;
  a.lat_deg = o.number_or("lat_deg", a.lat_deg, -89.0, 89.0);
  a.lon_deg = o.number_or("lon_deg", a.lon_deg, -360.0, 360.0);
  a.ground_h_m = o.number_or("ground_h_m", a.ground_h_m, -500.0, 6000.0);
  a.imu_height_m = o.number_or("imu_height_m", a.imu_height_m, 0.0, 20.0);
  a.parking_heading_deg = o.number_or("parking_heading_deg", a.parking_heading_deg, -360.0, 360.0);
  a.taxi_m = o.number_or("taxi_m", a.taxi_m, 20.0, 20000.0);
  a.runway_heading_deg = o.number_or("runway_heading_deg", a.runway_heading_deg, -360.0, 360.0);
  a.taxi_speed_mps = o.number_or("taxi_speed_mps", a.taxi_speed_mps, 1.0, 20.0);
  a.static_pre_s = o.number_or("static_pre_s", a.static_pre_s, 0.0, 86400.0);
  a.static_post_s = o.number_or("static_post_s", a.static_post_s, 0.0, 86400.0);
  o.finish();
  return a;
}

AircraftSpec aircraft_from(JsonObject o) {
  AircraftSpec a;
  a.speed_mps = o.number_or("speed_mps", a.speed_mps, 20.0, 300.0);
  a.transit_speed_mps = o.number_or("transit_speed_mps", a.transit_speed_mps, 20.0, 300.0);
  a.rotation_speed_mps = o.number_or("rotation_speed_mps", a.rotation_speed_mps, 10.0, 120.0);
  a.climb_rate_mps = o.number_or("climb_rate_mps", a.climb_rate_mps, 0.5, 30.0);
  a.bank_deg = o.number_or("bank_deg", a.bank_deg, 5.0, 45.0);
  a.accel_mps2 = o.number_or("accel_mps2", a.accel_mps2, 0.1, 5.0);
  a.takeoff_accel_mps2 = o.number_or("takeoff_accel_mps2", a.takeoff_accel_mps2, 0.5, 6.0);
  a.angle_of_attack_deg = o.number_or("angle_of_attack_deg", a.angle_of_attack_deg, -5.0, 15.0);
  a.crab_deg = o.number_or("crab_deg", a.crab_deg, -30.0, 30.0);
  a.roll_time_s = o.number_or("roll_time_s", a.roll_time_s, 0.3, 20.0);
  a.vertical_time_s = o.number_or("vertical_time_s", a.vertical_time_s, 0.3, 30.0);
  a.lever_arm_m = o.numbers_or("lever_arm_m", a.lever_arm_m);
  for (std::size_t i = 0; i < 3; ++i)
    if (std::abs(a.lever_arm_m[i]) > 50.0) o.fail("lever_arm_m", "components must be within ±50 m");
  if (a.rotation_speed_mps >= a.speed_mps) o.fail("rotation_speed_mps", "must be below speed_mps");
  o.finish();
  return a;
}

PatternSpec pattern_from(JsonObject o) {
  PatternSpec p;
  p.start_lat_deg = o.number_or("start_lat_deg", p.start_lat_deg, -89.0, 89.0);
  p.start_lon_deg = o.number_or("start_lon_deg", p.start_lon_deg, -360.0, 360.0);
  p.heading_deg = o.number_or("heading_deg", p.heading_deg, -360.0, 360.0);
  p.lines = static_cast<int>(o.integer_or("lines", p.lines, 1, 500));
  p.length_km = o.number_or("length_km", p.length_km, 1.0, 2000.0);
  p.spacing_km = o.number_or("spacing_km", p.spacing_km, 0.1, 200.0);
  p.altitude_m = o.number_or("altitude_m", p.altitude_m, 100.0, 15000.0);
  if (o.has("line_altitudes_m")) p.line_altitudes_m = o.number_list("line_altitudes_m");
  for (double h : p.line_altitudes_m)
    if (h < 100.0 || h > 15000.0) o.fail("line_altitudes_m", "heights must be within 100 … 15000 m");
  p.ties = static_cast<int>(o.integer_or("ties", p.ties, 0, 100));
  p.tie_spacing_km = o.number_or("tie_spacing_km", p.tie_spacing_km, 0.1, 1000.0);
  p.tie_altitude_m = o.number_or("tie_altitude_m", p.tie_altitude_m, 100.0, 15000.0);
  p.run_in_km = o.number_or("run_in_km", p.run_in_km, 0.5, 50.0);
  p.first_line = static_cast<int>(o.integer_or("first_line", p.first_line, 1, 500));
  p.last_line = static_cast<int>(o.integer_or("last_line", p.last_line, 0, 500));
  p.fly_lines = o.boolean_or("fly_lines", p.fly_lines);
  p.fly_ties = o.boolean_or("fly_ties", p.fly_ties);
  if (!p.fly_lines && (!p.fly_ties || p.ties == 0)) o.fail("fly_lines", "false and no tie lines flown: the flight flies nothing");
  if (p.first_line > p.lines) o.fail("first_line", "exceeds the number of lines");
  if (p.last_line != 0 && p.last_line < p.first_line) o.fail("last_line", "is before first_line");
  o.finish();
  return p;
}

TurbulenceSpec turbulence_from(JsonObject o) {
  TurbulenceSpec t;
  t.vertical_accel_rms_mps2 = o.number_or("vertical_accel_rms_mps2", t.vertical_accel_rms_mps2, 0.0, 5.0);
  t.roll_rms_deg = o.number_or("roll_rms_deg", t.roll_rms_deg, 0.0, 15.0);
  t.pitch_rms_deg = o.number_or("pitch_rms_deg", t.pitch_rms_deg, 0.0, 10.0);
  t.yaw_rms_deg = o.number_or("yaw_rms_deg", t.yaw_rms_deg, 0.0, 10.0);
  t.band_lo_hz = o.number_or("band_lo_hz", t.band_lo_hz, 0.001, 5.0);
  t.band_hi_hz = o.number_or("band_hi_hz", t.band_hi_hz, 0.001, 2.0);
  t.components = static_cast<int>(o.integer_or("components", t.components, 1, 200));
  if (t.band_hi_hz <= t.band_lo_hz) o.fail("band_hi_hz", "must be above band_lo_hz");
  o.finish();
  return t;
}

}  // namespace

Scenario scenario_from_json(const nlohmann::json& j) {
  JsonObject o(j, "scenario");
  Scenario s;
  s.name = o.string_or("name", s.name);
  s.seed = static_cast<unsigned>(o.integer_or("seed", s.seed, 0, 4294967295L));
  s.ideal = o.boolean_or("ideal", s.ideal);
  s.start_gps_s = o.number_or("start_gps_s", s.start_gps_s, 0.0, 1e10);
  s.imu_rate_hz = o.number_or("imu_rate_hz", s.imu_rate_hz, 50.0, 1000.0);
  s.truth_rate_hz = o.number_or("truth_rate_hz", s.truth_rate_hz, 0.1, 1000.0);
  if (o.has("airport")) s.airport = airport_from(o.object("airport"));
  if (o.has("aircraft")) s.aircraft = aircraft_from(o.object("aircraft"));
  if (o.has("pattern")) s.pattern = pattern_from(o.object("pattern"));
  if (o.has("turbulence")) s.turbulence = turbulence_from(o.object("turbulence"));
  if (o.has("gravity_field")) {
    JsonObject g = o.object("gravity_field");
    s.gravity = gravity_field_spec_from_json(g);
  } else {
    // The field follows the survey area unless placed explicitly.
    s.gravity.origin_lat_deg = s.pattern.start_lat_deg;
    s.gravity.origin_lon_deg = s.pattern.start_lon_deg;
  }
  if (o.has("imu")) {
    JsonObject g = o.object("imu");
    s.imu = imu_error_spec_from_json(g);
  }
  if (o.has("lab_errors")) {
    JsonObject g = o.object("lab_errors");
    s.lab_errors = lab_error_extension_from_json(g);
  }
  if (o.has("temperature")) {
    JsonObject g = o.object("temperature");
    s.temperature = temperature_profile_spec_from_json(g);
  }
  if (o.has("gnss")) {
    JsonObject g = o.object("gnss");
    s.gnss = gnss_error_spec_from_json(g);
  }
  // scenario.json, as `simulate` writes it, records what was flown (the
  // lines' times, the static periods, the reference gravity) under "truth".
  // It is output, not input: reading the file back ignores it, so that
  // `simulate --scenario DIR/scenario.json` flies the same flight again.
  (void)o.raw("truth");
  const double ratio = s.imu_rate_hz / s.truth_rate_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9)
    o.fail("truth_rate_hz", "must divide imu_rate_hz (truth epochs fall on IMU epochs)");
  o.finish();
  return s;
}

Scenario read_scenario_file(const std::string& path) {
  const nlohmann::json j = read_json_file(path);
  try {
    return scenario_from_json(j);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

nlohmann::json to_json(const Scenario& s) {
  const auto& a = s.airport;
  const auto& c = s.aircraft;
  const auto& p = s.pattern;
  const auto& t = s.turbulence;
  nlohmann::json j = {
      {"name", s.name},
      {"seed", s.seed},
      {"ideal", s.ideal},
      {"start_gps_s", s.start_gps_s},
      {"imu_rate_hz", s.imu_rate_hz},
      {"truth_rate_hz", s.truth_rate_hz},
      {"airport",
       {{"lat_deg", a.lat_deg}, {"lon_deg", a.lon_deg}, {"ground_h_m", a.ground_h_m},
        {"imu_height_m", a.imu_height_m}, {"parking_heading_deg", a.parking_heading_deg},
        {"taxi_m", a.taxi_m}, {"runway_heading_deg", a.runway_heading_deg},
        {"taxi_speed_mps", a.taxi_speed_mps}, {"static_pre_s", a.static_pre_s},
        {"static_post_s", a.static_post_s}}},
      {"aircraft",
       {{"speed_mps", c.speed_mps}, {"transit_speed_mps", c.transit_speed_mps},
        {"rotation_speed_mps", c.rotation_speed_mps}, {"climb_rate_mps", c.climb_rate_mps},
        {"bank_deg", c.bank_deg}, {"accel_mps2", c.accel_mps2},
        {"takeoff_accel_mps2", c.takeoff_accel_mps2},
        {"angle_of_attack_deg", c.angle_of_attack_deg}, {"crab_deg", c.crab_deg},
        {"roll_time_s", c.roll_time_s}, {"vertical_time_s", c.vertical_time_s},
        {"lever_arm_m", c.lever_arm_m}}},
      {"pattern",
       {{"start_lat_deg", p.start_lat_deg}, {"start_lon_deg", p.start_lon_deg},
        {"heading_deg", p.heading_deg}, {"lines", p.lines}, {"length_km", p.length_km},
        {"spacing_km", p.spacing_km}, {"altitude_m", p.altitude_m},
        {"line_altitudes_m", p.line_altitudes_m}, {"ties", p.ties},
        {"tie_spacing_km", p.tie_spacing_km}, {"tie_altitude_m", p.tie_altitude_m},
        {"run_in_km", p.run_in_km}, {"first_line", p.first_line}, {"last_line", p.last_line},
        {"fly_lines", p.fly_lines}, {"fly_ties", p.fly_ties}}},
      {"turbulence",
       {{"vertical_accel_rms_mps2", t.vertical_accel_rms_mps2}, {"roll_rms_deg", t.roll_rms_deg},
        {"pitch_rms_deg", t.pitch_rms_deg}, {"yaw_rms_deg", t.yaw_rms_deg},
        {"band_lo_hz", t.band_lo_hz}, {"band_hi_hz", t.band_hi_hz},
        {"components", t.components}}},
      {"gravity_field", to_json(s.gravity)},
      {"imu", to_json(s.imu)},
      {"temperature", to_json(s.temperature)},
      {"gnss", to_json(s.gnss)},
  };
  if (!s.lab_errors.empty()) j["lab_errors"] = to_json(s.lab_errors);
  return j;
}

const std::string& scenario_example_text() {
  static const std::string text = R"JSON({
  // strapgrav simulation scenario. Every key is optional; the values shown
  // are the defaults unless noted. Unknown keys are errors.
  "name": "example survey",
  "seed": 1,                    // master seed of every random process
  "ideal": false,               // true: error-free IMU and GNSS (validation runs)
  "start_gps_s": 1047384000,    // GPS seconds since 1980-01-06 (here 2013-03-15 12:00 GPS)
  "imu_rate_hz": 300,           // 50 ... 1000 Hz
  "truth_rate_hz": 10,          // truth.csv rate; must divide imu_rate_hz

  "airport": {
    "lat_deg": 50.0, "lon_deg": 10.0,   // parking position
    "ground_h_m": 300.0,                // ellipsoidal height of the apron and runway
    "imu_height_m": 1.5,                // IMU reference point above the ground
    "parking_heading_deg": 0.0,
    "taxi_m": 600.0,                    // taxi along the parking heading, then turn
    "runway_heading_deg": 90.0,         // take-off and landing direction
    "taxi_speed_mps": 6.0,
    "static_pre_s": 900.0,              // static period before taxi (alignment, closure)
    "static_post_s": 900.0              // static period after taxi back
  },

  "aircraft": {
    "speed_mps": 90.0,                  // survey ground speed on the lines
    "transit_speed_mps": 100.0,
    "rotation_speed_mps": 45.0,
    "climb_rate_mps": 5.0,              // climb and descent rate limit
    "bank_deg": 20.0,                   // bank angle in the turns
    "accel_mps2": 1.5, "takeoff_accel_mps2": 2.0,
    "angle_of_attack_deg": 2.5,         // pitch above the flight path
    "crab_deg": 0.0,                    // yaw minus track (steady wind)
    "roll_time_s": 1.5, "vertical_time_s": 3.0,
    "lever_arm_m": [0.0, 0.0, -1.5]     // IMU -> GNSS antenna, body FRD, m
  },

  "pattern": {
    "start_lat_deg": 50.05, "start_lon_deg": 10.05,   // start of line 1
    "heading_deg": 0.0,                 // line 1's heading; lines alternate
    "lines": 4, "length_km": 40.0,
    "spacing_km": 5.0,                  // to the right of line 1's heading
    "altitude_m": 3000.0,               // ellipsoidal height of the lines
    "line_altitudes_m": [],             // optional per-line heights (altitude changes)
    "ties": 1, "tie_spacing_km": 20.0, "tie_altitude_m": 3000.0,
    "run_in_km": 4.0,                   // straight run-in and run-out at each end
    "first_line": 1, "last_line": 0,    // fly a subset (0 = to the last line)
    "fly_lines": true,                  // false: tie lines only (with fly_ties)
    "fly_ties": true
  },

  "turbulence": {                       // band-limited, sums of sinusoids
    "vertical_accel_rms_mps2": 0.3,
    "roll_rms_deg": 1.0, "pitch_rms_deg": 0.4, "yaw_rms_deg": 0.3,
    "band_lo_hz": 0.02, "band_hi_hz": 0.5,
    "components": 12
  },

  // Synthetic field: gradient of buried point masses (harmonic, curl-free).
  // Defaults to the survey area (pattern start) when absent.
  "gravity_field": { "rms_mgal": 30.0, "reference_height_m": 3000.0, "seed": 1 },

  // IMU error model: a named profile ("navigation-grade", "tactical-grade",
  // "ideal") with optional overrides, see engine/sensors/imu_error_spec.hpp.
  "imu": { "profile": "navigation-grade" },

  // Optional: the lab simulator's quadratic accelerometer response (µg/g²,
  // products xx, yy, zz, xy, xz, yz per sensor axis), so that a flight and a
  // lab session (strapgrav simulate-lab) simulate the same sensor:
  // "lab_errors": { "quadratic_ug_per_g2": { "z": [0, 0, 40, 0, 25, -15] } },

  // Sensor temperature: warm-up from ambient towards operating temperature.
  "temperature": { "ambient_c": 15.0, "operating_c": 35.0, "warmup_tau_s": 5400.0 },

  // GNSS: rate, white and correlated noise, outages (relative seconds).
  "gnss": { "rate_hz": 1.0, "outages": [] }
}
)JSON";
  return text;
}

}  // namespace strapgrav
