// The campaign scenario (see campaign_scenario.hpp).
#include "engine/simulation/campaign_scenario.hpp"

#include <algorithm>
#include <stdexcept>

#include "engine/formats/json_reader.hpp"

namespace strapgrav {

namespace {

/// Seconds per day.
constexpr double kDay_s = 86400.0;

/// Keys of the survey that belong to each flight instead (top level, pattern).
const std::vector<std::string> kPerFlightSurveyKeys{"seed", "name"};
const std::vector<std::string> kPerFlightPatternKeys{"first_line", "last_line", "fly_lines", "fly_ties"};

/// A flight name that is a plain directory name.
bool valid_flight_name(const std::string& n) {
  if (n.empty() || n.size() > 64 || n[0] == '.') return false;
  return std::all_of(n.begin(), n.end(), [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '-' ||
           ch == '_' || ch == '.';
  });
}

/// Refuses the survey keys that each flight sets itself, pointing at the flight key.
void refuse_per_flight_keys(const nlohmann::json& survey) {
  if (!survey.is_object()) return;  // the survey parser names it
  for (const std::string& k : kPerFlightSurveyKeys)
    if (survey.contains(k))
      throw InputError("campaign.survey." + k, "set per flight (campaign.flights[]." + k + ")");
  const auto p = survey.find("pattern");
  if (p == survey.end() || !p->is_object()) return;
  for (const std::string& k : kPerFlightPatternKeys)
    if (p->contains(k))
      throw InputError("campaign.survey.pattern." + k, "set per flight (campaign.flights[]." + k + ")");
}

/// The flight's temperature: the survey's profile with the flight's keys over it.
TemperatureProfileSpec flight_temperature(JsonObject& f, const TemperatureProfileSpec& survey) {
  if (!f.has("temperature")) return survey;
  const nlohmann::json* own = f.raw("temperature");
  if (!own->is_object()) f.fail("temperature", "expected an object");
  nlohmann::json merged = to_json(survey);
  for (const auto& [k, v] : own->items()) merged[k] = v;
  JsonObject t(merged, f.path_of("temperature"));
  return temperature_profile_spec_from_json(t);
}

CampaignFlight flight_from(JsonObject f, const Scenario& survey) {
  CampaignFlight c;
  c.name = f.string("name");
  if (!valid_flight_name(c.name))
    f.fail("name", "'" + c.name + "' is not a plain directory name (1–64 letters, digits, '-', '_', '.'; not starting with '.')");
  c.day = static_cast<int>(f.integer_or("day", c.day, 0, 36600));
  c.start_offset_s = f.number_or("start_offset_s", c.start_offset_s, -kDay_s, kDay_s);
  c.seed = static_cast<unsigned>(f.integer("seed", 0, 4294967295L));
  const PatternSpec& p = survey.pattern;
  c.fly_lines = f.boolean_or("fly_lines", c.fly_lines);
  c.first_line = static_cast<int>(f.integer_or("first_line", c.first_line, 1, p.lines));
  c.last_line = static_cast<int>(f.integer_or("last_line", c.last_line, 0, p.lines));
  if (c.last_line != 0 && c.last_line < c.first_line) f.fail("last_line", "is before first_line");
  c.fly_ties = f.boolean_or("fly_ties", c.fly_ties);
  if (c.fly_ties && p.ties == 0) f.fail("fly_ties", "the survey's pattern has no tie lines (survey.pattern.ties 0)");
  if (!c.fly_lines && !c.fly_ties) f.fail("fly_lines", "false and fly_ties false: the flight flies nothing");
  c.temperature = flight_temperature(f, survey.temperature);
  f.finish();
  return c;
}

nlohmann::json to_json(const CampaignFlight& f) {
  nlohmann::json t = to_json(f.temperature);
  return {{"name", f.name},           {"day", f.day},
          {"start_offset_s", f.start_offset_s}, {"seed", f.seed},
          {"fly_lines", f.fly_lines}, {"first_line", f.first_line},
          {"last_line", f.last_line}, {"fly_ties", f.fly_ties},
          {"temperature", t}};
}

/// Two flights may not start at the same time (overlaps of flights of
/// different start times are checked once their durations are known,
/// campaign_simulation.hpp).
void check_distinct(const std::vector<CampaignFlight>& flights) {
  for (std::size_t i = 0; i < flights.size(); ++i)
    for (std::size_t k = 0; k < i; ++k) {
      const std::string at = std::string("campaign.flights[").append(std::to_string(i)).append("]");
      if (flights[k].name == flights[i].name)
        throw InputError(at + ".name", "'" + flights[i].name + "' is also the name of flights[" + std::to_string(k) + "]");
      if (flights[k].day == flights[i].day && flights[k].start_offset_s == flights[i].start_offset_s)
        throw InputError(at + ".start_offset_s", "flight '" + flights[i].name + "' starts at the same time as '" +
                                                     flights[k].name + "' (same day and start_offset_s)");
    }
}

}  // namespace

CampaignScenario campaign_scenario_from_json(const nlohmann::json& j) {
  JsonObject o(j, "campaign");
  CampaignScenario c;
  c.name = o.string_or("name", c.name);
  if (o.has("survey")) {
    const nlohmann::json* survey = o.raw("survey");
    refuse_per_flight_keys(*survey);
    try {
      c.survey = scenario_from_json(*survey);
    } catch (const InputError& e) {
      // The scenario parser names its fields "scenario.…": here they are the survey's.
      const std::string field = e.field().rfind("scenario", 0) == 0 ? "campaign.survey" + e.field().substr(8) : e.field();
      if (field.empty()) throw InputError(std::string("campaign.survey: ") + e.what());
      const std::string what = e.what();
      throw InputError(field, what.substr(std::min(what.size(), e.field().size() + 2)));
    }
  }
  if (o.has("turn_on_bias_sigma")) {
    JsonObject t = o.object("turn_on_bias_sigma");
    c.turn_on = turn_on_bias_spread_from_json(t);
  }
  for (JsonObject& f : o.objects("flights")) c.flights.push_back(flight_from(std::move(f), c.survey));
  if (c.flights.empty()) o.fail("flights", "a campaign needs at least one flight");
  check_distinct(c.flights);
  // campaign.json, as `simulate-campaign` writes it, records what was flown
  // under "flown" (output, as scenario.json's "truth"): reading it back
  // ignores it, so that the file simulates the same campaign again.
  (void)o.raw("flown");
  o.finish();
  return c;
}

CampaignScenario read_campaign_scenario_file(const std::string& path) {
  const nlohmann::json j = read_json_file(path);
  try {
    return campaign_scenario_from_json(j);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

nlohmann::json to_json(const CampaignScenario& c) {
  nlohmann::json survey = to_json(c.survey);
  for (const std::string& k : kPerFlightSurveyKeys) survey.erase(k);
  for (const std::string& k : kPerFlightPatternKeys) survey["pattern"].erase(k);
  nlohmann::json flights = nlohmann::json::array();
  for (const CampaignFlight& f : c.flights) flights.push_back(to_json(f));
  return {{"name", c.name}, {"survey", survey}, {"turn_on_bias_sigma", to_json(c.turn_on)}, {"flights", flights}};
}

Scenario flight_scenario(const CampaignScenario& c, std::size_t index) {
  const CampaignFlight& f = c.flights.at(index);
  Scenario s = c.survey;
  s.name = c.name + ": " + f.name;
  s.seed = f.seed;
  s.start_gps_s = c.survey.start_gps_s + kDay_s * f.day + f.start_offset_s;
  s.pattern.fly_lines = f.fly_lines;
  s.pattern.first_line = f.first_line;
  s.pattern.last_line = f.last_line;
  s.pattern.fly_ties = f.fly_ties;
  s.temperature = f.temperature;
  s.imu = draw_turn_on_biases(c.survey.imu, c.turn_on, f.seed);
  // The scenario as its scenario.json gives it: the units of the JSON (µg,
  // °/h, arcsec) need not round-trip the drawn SI values to the last bit,
  // so the JSON is read back until it reproduces itself (once or twice).
  nlohmann::json j = to_json(s);
  for (int round = 0; round < 8; ++round) {
    Scenario back = scenario_from_json(j);
    nlohmann::json again = to_json(back);
    if (again == j) return back;
    j = std::move(again);
  }
  throw std::logic_error("flight_scenario: the scenario of flight '" + f.name + "' does not settle in JSON");
}

}  // namespace strapgrav

namespace strapgrav {

const std::string& campaign_scenario_example_text() {
  static const std::string text = R"JSON({
  // strapgrav campaign scenario: several flights of one survey over one
  // gravity field. Unknown keys are errors. `strapgrav simulate-campaign
  // --scenario C.json --out DIR` writes DIR/FLIGHT/{imu.csv, gnss.csv,
  // truth.csv, scenario.json, config.json} per flight and DIR/campaign.json.
  "name": "example campaign",

  // The survey: an ordinary scenario (strapgrav simulate --example lists
  // every key), shared by all flights: airport, aircraft, pattern, gravity
  // field, IMU, GNSS, turbulence, rates. Its start_gps_s is day 0 of the
  // campaign; its temperature is every flight's default. Set per flight,
  // not here: seed, name and the pattern's first_line, last_line,
  // fly_lines, fly_ties.
  "survey": {
    "start_gps_s": 1047384000,          // day 0: 2013-03-15 12:00 GPS
    "imu_rate_hz": 300,
    "airport": { "lat_deg": 50.0, "lon_deg": 10.0, "static_pre_s": 900, "static_post_s": 900 },
    "pattern": {
      "start_lat_deg": 50.05, "start_lon_deg": 10.05, "heading_deg": 0.0,
      "lines": 6, "length_km": 80.0, "spacing_km": 12.0, "altitude_m": 3000.0,
      "ties": 4, "tie_spacing_km": 20.0, "tie_altitude_m": 3000.0
    },
    // One field for the whole campaign (absent: centred on the pattern start).
    "gravity_field": { "origin_lat_deg": 50.4, "origin_lon_deg": 10.47, "extent_km": 250.0,
                       "rms_mgal": 30.0, "seed": 7 },
    "imu": { "profile": "navigation-grade" },   // its thermal Z bias: 1.5 µg/°C + 0.02 µg/°C²
    "temperature": { "ambient_c": 15.0, "operating_c": 35.0, "warmup_tau_s": 5400.0, "power_on_s": -1800.0 }
  },

  // Scatter of the IMU's turn-on biases between flights (1 σ per axis): each
  // flight draws its own from its seed, around the survey IMU's biases.
  "turn_on_bias_sigma": { "accel_ug": 5.0, "gyro_deg_per_h": 0.001 },

  // The flights, each on its day with its part of the pattern. Keys:
  //   name            directory of the flight (letters, digits, - _ .), unique
  //   day             days after the survey's start_gps_s (default 0)
  //   start_offset_s  start within that day, s (default 0)
  //   seed            required: sensor noise, GNSS, turbulence, turn-on biases
  //   fly_lines, first_line, last_line   lines flown (default true, 1, 0 = the last)
  //   fly_ties        fly the pattern's tie lines after the lines (default false)
  //   temperature     keys over the survey's temperature (the day's ambient)
  "flights": [
    { "name": "F1-grid", "day": 0, "seed": 101, "first_line": 1, "last_line": 4,
      "temperature": { "ambient_c": 12.0, "operating_c": 33.0 } },
    { "name": "F2-ties", "day": 1, "seed": 102, "fly_lines": false, "fly_ties": true,
      "temperature": { "ambient_c": 20.0, "operating_c": 38.0 } },
    { "name": "F3-mixed", "day": 3, "seed": 103, "first_line": 5, "fly_ties": true,
      "temperature": { "ambient_c": 8.0, "operating_c": 30.0 } }
  ]
}
)JSON";
  return text;
}

}  // namespace strapgrav
