// The campaign scenario (engine/simulation/campaign_scenario.hpp): parsing,
// expansion into flights, bad input, and `strapgrav simulate-campaign`.
#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

#include "engine/formats/json_text.hpp"
#include "engine/simulation/campaign_scenario.hpp"
#include "engine/simulation/campaign_simulation.hpp"
#include "engine/simulation/flight_path.hpp"
#include "tests/unit/cli_runner.hpp"
#include "tests/unit/test_support.hpp"

using namespace strapgrav;
using strapgrav::test::error_of;
using strapgrav::test::file_bytes;

namespace {

nlohmann::json example_json() { return parse_json_text(campaign_scenario_example_text(), "example"); }

/// The line ids a scenario flies.
std::vector<std::string> flown_lines(const Scenario& s) {
  std::vector<std::string> ids;
  for (const FlownLine& l : generate_flight_path(s).lines) ids.push_back(l.id);
  return ids;
}

/// A small campaign that flies in seconds: 50 Hz, 3 lines of 6 km, 2 ties.
nlohmann::json small_campaign() {
  return nlohmann::json::parse(R"({
    "name": "small",
    "survey": {"imu_rate_hz": 50, "start_gps_s": 1047384000,
               "airport": {"static_pre_s": 60, "static_post_s": 60, "taxi_m": 300},
               "pattern": {"lines": 3, "length_km": 6, "spacing_km": 2, "ties": 2, "tie_spacing_km": 3,
                           "altitude_m": 1500, "tie_altitude_m": 1500, "run_in_km": 1}},
    "flights": [
      {"name": "A", "day": 0, "seed": 1, "first_line": 1, "last_line": 2},
      {"name": "B", "day": 1, "seed": 2, "fly_lines": false, "fly_ties": true, "temperature": {"ambient_c": 25}},
      {"name": "C", "day": 1, "start_offset_s": 7200, "seed": 3, "first_line": 3, "fly_ties": true}
    ]})");
}

}  // namespace

// The example is complete and the flights fly their parts of the pattern.
TEST(CampaignScenario, ExampleFliesItsSubsets) {
  const CampaignScenario c = campaign_scenario_from_json(example_json());
  ASSERT_EQ(c.flights.size(), 3u);
  EXPECT_EQ(flown_lines(flight_scenario(c, 0)), (std::vector<std::string>{"L1", "L2", "L3", "L4"}));
  EXPECT_EQ(flown_lines(flight_scenario(c, 1)), (std::vector<std::string>{"T1", "T2", "T3", "T4"}));
  EXPECT_EQ(flown_lines(flight_scenario(c, 2)), (std::vector<std::string>{"L5", "L6", "T1", "T2", "T3", "T4"}));
  // Every key of the example is read (strict parsing) and it round-trips.
  EXPECT_EQ(to_json(campaign_scenario_from_json(to_json(c))), to_json(c));
}

// One field, one pattern, one instrument; per flight its time, seed,
// temperature and turn-on biases.
TEST(CampaignScenario, FlightsShareTheSurveyAndDifferWhereTheyShould) {
  const CampaignScenario c = campaign_scenario_from_json(example_json());
  std::vector<Scenario> s;
  for (std::size_t i = 0; i < c.flights.size(); ++i) s.push_back(flight_scenario(c, i));
  for (std::size_t i = 0; i < s.size(); ++i) {
    const nlohmann::json j = to_json(s[i]);
    EXPECT_EQ(j["gravity_field"], to_json(s[0])["gravity_field"]) << i;
    EXPECT_EQ(j["gravity_field"]["origin_lat_deg"], 50.4);
    EXPECT_EQ(j["airport"], to_json(c.survey)["airport"]) << i;
    EXPECT_EQ(j["gnss"], to_json(c.survey)["gnss"]) << i;
    nlohmann::json p = j["pattern"], q = to_json(c.survey)["pattern"];
    for (const char* k : {"first_line", "last_line", "fly_lines", "fly_ties"}) p.erase(k), q.erase(k);
    EXPECT_EQ(p, q) << i;
    EXPECT_EQ(s[i].seed, c.flights[i].seed);
    EXPECT_DOUBLE_EQ(s[i].start_gps_s, c.survey.start_gps_s + 86400.0 * c.flights[i].day);
    EXPECT_EQ(s[i].imu.accel.scale_ppm, c.survey.imu.accel.scale_ppm);  // the instrument's own errors
    // The flight's temperature keys over the survey's.
    EXPECT_DOUBLE_EQ(s[i].temperature.ambient_c, c.flights[i].temperature.ambient_c);
    EXPECT_DOUBLE_EQ(s[i].temperature.warmup_tau_s, c.survey.temperature.warmup_tau_s);
  }
  EXPECT_EQ(s[1].temperature.ambient_c, 20.0);
  EXPECT_EQ(s[2].temperature.operating_c, 30.0);
  // Turn-on biases: each flight its own, within a few σ (5 µg) of the survey's.
  const double ug = kMicroG_mps2;
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_NE(s[i].imu.accel.bias, c.survey.imu.accel.bias) << i;
    EXPECT_LT((s[i].imu.accel.bias - c.survey.imu.accel.bias).cwiseAbs().maxCoeff(), 25.0 * ug) << i;
    EXPECT_NE(s[i].imu.gyro.bias, c.survey.imu.gyro.bias) << i;
    for (std::size_t k = 0; k < i; ++k) EXPECT_NE(s[i].imu.accel.bias, s[k].imu.accel.bias);
  }
  // The expansion is deterministic, and a zero spread keeps the survey's biases.
  EXPECT_EQ(to_json(flight_scenario(c, 1)), to_json(s[1]));
  CampaignScenario fixed = c;
  fixed.turn_on = {0.0, 0.0};
  EXPECT_EQ(flight_scenario(fixed, 1).imu.accel.bias, c.survey.imu.accel.bias);
  // Each flight's scenario is the fixed point of its JSON.
  for (const Scenario& f : s) EXPECT_EQ(to_json(scenario_from_json(to_json(f))), to_json(f));
}

TEST(CampaignScenario, BadInputNamesTheField) {
  auto err = [](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = small_campaign();
    edit(j);
    return error_of([&] { (void)campaign_scenario_from_json(j); });
  };
  auto has = [](const std::string& msg, const std::string& part) {
    return msg.find(part) != std::string::npos ? ::testing::AssertionSuccess()
                                               : ::testing::AssertionFailure() << msg;
  };
  EXPECT_TRUE(has(err([](auto& j) { j["survey"]["seed"] = 3; }), "campaign.survey.seed: set per flight"));
  EXPECT_TRUE(has(err([](auto& j) { j["survey"]["pattern"]["fly_ties"] = false; }),
                  "campaign.survey.pattern.fly_ties: set per flight"));
  EXPECT_TRUE(has(err([](auto& j) { j["survey"]["pattern"]["lines"] = 0; }), "campaign.survey.pattern.lines: must be >= 1"));
  EXPECT_TRUE(has(err([](auto& j) { j["survey"]["colour"] = 1; }), "campaign.survey.colour: unknown field"));
  EXPECT_TRUE(has(err([](auto& j) { j["flights"] = nlohmann::json::array(); }), "campaign.flights: a campaign needs"));
  EXPECT_TRUE(has(err([](auto& j) { j["flights"][0].erase("seed"); }), "campaign.flights[0].seed: missing"));
  EXPECT_TRUE(has(err([](auto& j) { j["flights"][1]["name"] = "../B"; }), "campaign.flights[1].name: '../B' is not"));
  EXPECT_TRUE(has(err([](auto& j) { j["flights"][2]["name"] = "A"; }), "campaign.flights[2].name: 'A' is also"));
  EXPECT_TRUE(has(err([](auto& j) { j["flights"][0]["first_line"] = 4; }), "campaign.flights[0].first_line: must be <= 3"));
  EXPECT_TRUE(has(err([](auto& j) { j["flights"][0]["first_line"] = 2, j["flights"][0]["last_line"] = 1; }),
                  "campaign.flights[0].last_line: is before first_line"));
  EXPECT_TRUE(has(err([](auto& j) { j["flights"][1]["fly_ties"] = false; }),
                  "campaign.flights[1].fly_lines: false and fly_ties false"));
  EXPECT_TRUE(has(err([](auto& j) { j["survey"]["pattern"]["ties"] = 0; }),
                  "campaign.flights[1].fly_ties: the survey's pattern has no tie lines"));
  EXPECT_TRUE(has(err([](auto& j) { j["flights"][1]["temperature"]["ambient"] = 3; }),
                  "campaign.flights[1].temperature.ambient: unknown field"));
  EXPECT_TRUE(has(err([](auto& j) { j["flights"][1]["temperature"]["ambient_c"] = 300; }),
                  "campaign.flights[1].temperature.ambient_c"));
  EXPECT_TRUE(has(err([](auto& j) { j["flights"][2]["day"] = 1, j["flights"][2]["start_offset_s"] = 0; }),
                  "campaign.flights[2].start_offset_s: flight 'C' starts at the same time as 'B'"));
  EXPECT_TRUE(has(err([](auto& j) { j["flights"][0]["lines"] = 2; }), "campaign.flights[0].lines: unknown field"));
  EXPECT_TRUE(has(err([](auto& j) { j["turn_on_bias_sigma"]["accel_ug"] = -1; }),
                  "campaign.turn_on_bias_sigma.accel_ug: must be >= 0"));
}

// The ordinary scenario's pattern can fly tie lines only.
TEST(CampaignScenario, PatternFliesTieLinesOnly) {
  Scenario s = scenario_from_json(small_campaign()["survey"]);
  s.pattern.fly_lines = false;
  EXPECT_EQ(flown_lines(s), (std::vector<std::string>{"T1", "T2"}));
  EXPECT_FALSE(scenario_from_json(to_json(s)).pattern.fly_lines);
  nlohmann::json j = to_json(s);
  j["pattern"]["fly_ties"] = false;
  EXPECT_NE(error_of([&] { (void)scenario_from_json(j); }).find("scenario.pattern.fly_lines: false and no tie lines"),
            std::string::npos);
}

// Two flights in the air at once are refused before anything is written.
TEST(CampaignScenario, OverlappingFlightsAreRefused) {
  nlohmann::json j = small_campaign();
  j["flights"][2]["start_offset_s"] = 600;  // B flies for longer than 10 min
  const std::string e = error_of([&] { (void)CampaignSimulation(campaign_scenario_from_json(j)); });
  EXPECT_NE(e.find("campaign.flights[2].start_offset_s: flight 'C' starts"), std::string::npos) << e;
  EXPECT_NE(e.find("before 'B'"), std::string::npos) << e;
}

// `strapgrav simulate-campaign`: each flight's directory is what `simulate`
// writes for its scenario.json, bit for bit; campaign.json records the
// flights and reads back as the same campaign; bad input writes nothing.
TEST(CampaignScenario, SimulateCampaignWritesFlightsThatSimulateReproduces) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("strapgrav_campsim_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  { std::ofstream(dir / "c.json") << small_campaign().dump(2); }
  int status = -1;
  std::string out = test::run_cli("simulate-campaign --quiet --scenario " + (dir / "c.json").string() + " --out " +
                                      (dir / "out").string(), &status);
  ASSERT_EQ(status, 0) << out;
  const nlohmann::json cj = nlohmann::json::parse(file_bytes(dir / "out" / "campaign.json"));
  ASSERT_EQ(cj["flown"].size(), 3u);
  EXPECT_EQ(cj["flown"][1]["lines"], nlohmann::json({"T1", "T2"}));
  EXPECT_EQ(cj["flown"][1]["date"], "2013-03-16");
  EXPECT_EQ(cj["flown"][2]["lines"], nlohmann::json({"L3", "T1", "T2"}));
  EXPECT_EQ(to_json(read_campaign_scenario_file((dir / "out" / "campaign.json").string())),
            to_json(campaign_scenario_from_json(small_campaign())));
  for (const char* f : {"A", "B", "C"}) {
    const fs::path flight = dir / "out" / f;
    out = test::run_cli("simulate --quiet --scenario " + (flight / "scenario.json").string() + " --out " +
                            (dir / "again").string(), &status);
    ASSERT_EQ(status, 0) << out;
    for (const char* file : {"imu.csv", "gnss.csv", "truth.csv", "scenario.json", "config.json"}) {
      const std::string a = file_bytes(flight / file);
      EXPECT_GT(a.size(), 100u) << f << "/" << file;
      EXPECT_TRUE(a == file_bytes(dir / "again" / file)) << f << "/" << file << " differs";
    }
  }
  // Bad input: a one-line reason, no output directory.
  nlohmann::json bad = small_campaign();
  bad["flights"][2]["start_offset_s"] = 600;
  { std::ofstream(dir / "bad.json") << bad.dump(2); }
  out = test::run_cli("simulate-campaign --quiet --scenario " + (dir / "bad.json").string() + " --out " +
                          (dir / "bad").string(), &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("bad.json: campaign.flights[2].start_offset_s"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "bad"));
  // --example prints the commented example, which parses.
  out = test::run_cli("simulate-campaign --example", &status);
  ASSERT_EQ(status, 0);
  EXPECT_EQ(out, campaign_scenario_example_text());
  fs::remove_all(dir);
}
