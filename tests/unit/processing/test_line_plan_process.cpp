// `strapgrav simulate` writes the pattern's line plan and `strapgrav process`
// names the lines by it (issue 14 acceptance, end to end through the CLI):
// every planned line found with its name, ties found, no approach leg, the
// same names without the plan; a plan line not flown is a warning, a bad
// plan stops the run before any output.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <unistd.h>
#include <vector>

#include "engine/formats/gravity_csv.hpp"
#include "tests/unit/cli_runner.hpp"
#include "tests/unit/test_support.hpp"

namespace fs = std::filesystem;
using strapgrav::test::run_cli;

namespace {

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(std::ifstream(p)); }

/// Runs `process` on the simulation in `sim` with `config` (written beside it).
nlohmann::json process(const fs::path& sim, const std::string& name, const nlohmann::json& config, int* status,
                       std::string* out = nullptr) {
  std::ofstream(sim / (name + ".json")) << config.dump();
  const std::string o = run_cli("process --quiet --imu " + (sim / "imu.csv").string() + " --gnss " +
                                    (sim / "gnss.csv").string() + " --config " + (sim / (name + ".json")).string() +
                                    " --out " + (sim / name).string(),
                                status);
  if (out) *out = o;
  return *status == 0 ? read_json(sim / name / "lines.json") : nlohmann::json();
}

}  // namespace

TEST(LinePlanProcess, SimulatedFlightWithAndWithoutItsPlan) {
  const fs::path dir = fs::temp_directory_path() / ("strapgrav-lineplan-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // A 50-min flight: 3 lines of 20 km (the first reached at line height),
  // a tie flown 300 m higher; 100-Hz IMU to keep it fast.
  std::ofstream(dir / "s.json") << R"({"seed": 3, "imu_rate_hz": 100,
      "airport": {"static_pre_s": 300, "static_post_s": 300, "taxi_m": 300},
      "pattern": {"start_lat_deg": 50.02, "start_lon_deg": 10.02, "lines": 3, "length_km": 20,
                  "spacing_km": 4, "ties": 1, "altitude_m": 1500, "tie_altitude_m": 1800},
      "gravity_field": {"origin_lat_deg": 50.1, "origin_lon_deg": 10.1, "extent_km": 60}})";
  const fs::path sim = dir / "sim";
  int status = 0;
  const std::string so = run_cli("simulate --quiet --scenario " + (dir / "s.json").string() + " --out " + sim.string(),
                                 &status);
  ASSERT_EQ(status, 0) << so;
  ASSERT_TRUE(fs::exists(sim / "lines_plan.csv"));
  const nlohmann::json truth = read_json(sim / "scenario.json")["truth"]["lines"];
  const nlohmann::json config = read_json(sim / "config.json");

  nlohmann::json with_plan = config;
  with_plan["lines"] = {{"plan", "lines_plan.csv"}};  // relative to the config's directory
  const nlohmann::json lp = process(sim, "planned", with_plan, &status);
  ASSERT_EQ(status, 0);
  ASSERT_EQ(lp["plan"]["planned"], 4);
  EXPECT_TRUE(lp["plan"]["not_flown"].empty()) << lp["plan"];
  ASSERT_EQ(lp["lines"].size(), truth.size());
  // Each line by its plan name, starting and ending where the aircraft
  // passes the plan's ends to within 2 s (one product sample, ≈ 180 m).
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const nlohmann::json& l = lp["lines"][k];
    EXPECT_EQ(l["id"], truth[k]["plan_name"]);
    EXPECT_EQ(l["source"], "plan");
    EXPECT_NEAR(l["t_start"].get<double>(), truth[k]["t_start_s"].get<double>(), 2.0) << l["id"];
    EXPECT_NEAR(l["t_end"].get<double>(), truth[k]["t_end_s"].get<double>(), 2.0) << l["id"];
    EXPECT_NEAR(l["mean_h_m"].get<double>(), truth[k]["altitude_m"].get<double>(), 50.0) << l["id"];
    EXPECT_GT(l["coverage"].get<double>(), 0.98) << l["id"];
  }
  EXPECT_EQ(lp["lines"].back()["id"], "T1");
  // gravity.csv carries the names, on the lines' rows only.
  std::set<std::string> ids;
  for (const strapgrav::ProductRow& r : strapgrav::read_gravity_csv((sim / "planned" / "gravity.csv").string()))
    if (!r.line.empty()) ids.insert(r.line);
  EXPECT_EQ(ids, (std::set<std::string>{"L101", "L102", "L103", "T1"}));

  // Without the plan: the same names, the lines spanning the plan's (with at
  // most their 4-km run-in and run-out), nothing else.
  const nlohmann::json ld = process(sim, "detected", config, &status);
  ASSERT_EQ(status, 0);
  EXPECT_FALSE(ld.contains("plan"));
  ASSERT_EQ(ld["lines"].size(), truth.size()) << ld.dump(1);
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const nlohmann::json& l = ld["lines"][k];
    EXPECT_EQ(l["id"], truth[k]["plan_name"]);
    EXPECT_EQ(l["source"], "detected");
    EXPECT_LT(l["t_start"].get<double>(), truth[k]["t_start_s"].get<double>() + 30.0) << l["id"];
    EXPECT_GT(l["t_start"].get<double>(), truth[k]["t_start_s"].get<double>() - 60.0) << l["id"];
    EXPECT_GT(l["t_end"].get<double>(), truth[k]["t_end_s"].get<double>() - 30.0) << l["id"];
    EXPECT_LT(l["t_end"].get<double>(), truth[k]["t_end_s"].get<double>() + 60.0) << l["id"];
  }

  // A planned line never flown: reported in lines.json and as a warning.
  std::ofstream(sim / "more.csv") << strapgrav::test::file_bytes(sim / "lines_plan.csv")
                                  << "L104,51.0,10.0,51.2,10.0\n";
  with_plan["lines"] = {{"plan", "more.csv"}};
  std::string out;
  const nlohmann::json lm = process(sim, "more", with_plan, &status, &out);
  ASSERT_EQ(status, 0) << out;
  EXPECT_EQ(lm["plan"]["not_flown"], nlohmann::json::array({"L104"}));
  const nlohmann::json report = read_json(sim / "more" / "report.json");
  std::vector<nlohmann::json> plan_warnings;
  for (const nlohmann::json& w : report["warnings"])
    if (w["code"] == "planned_line_not_flown") plan_warnings.push_back(w);
  ASSERT_EQ(plan_warnings.size(), 1u) << report["warnings"].dump();
  EXPECT_EQ(plan_warnings[0]["figures"]["line"], "L104");
  EXPECT_NE(plan_warnings[0]["message"].get<std::string>().find("L104"), std::string::npos);
  EXPECT_NE(out.find("planned line L104 was not flown"), std::string::npos) << out;
  EXPECT_EQ(report["line_plan"]["not_flown"], lm["plan"]["not_flown"]);

  // A bad plan: refused naming the file and line, nothing written.
  std::ofstream(sim / "bad.csv") << "name,lat1_deg,lon1_deg,lat2_deg,lon2_deg\nL101,50,10,50.2\n";
  with_plan["lines"] = {{"plan", "bad.csv"}};
  (void)process(sim, "bad", with_plan, &status, &out);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("bad.csv:2"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(sim / "bad"));
  fs::remove_all(dir);
}
