// The error-propagation study of in-flight accelerometer bias changes
// (engine/bias_change_study.hpp): under the default filter most of a 1 mGal
// step on a line ends up in the gravity product; the shares add up; the
// table, plot, JSON and CLI.
#include <gtest/gtest.h>

#include "tests/unit/cli_runner.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <unistd.h>

#include "engine/analysis/bias_change_study.hpp"
#include "engine/formats/json_reader.hpp"
#include "engine/simulation/scenario.hpp"

using namespace strapgrav;

namespace {

/// A short survey flight: the example scenario with two 20 km lines, no tie
/// line, 5-minute parking periods and a 100 Hz IMU (navigation grade).
nlohmann::json small_scenario_json() {
  nlohmann::json j = nlohmann::json::parse(scenario_example_text(), nullptr, true, true);
  j["name"] = "bias-change test";
  j["imu_rate_hz"] = 100;
  j["airport"]["static_pre_s"] = 300.0;
  j["airport"]["static_post_s"] = 300.0;
  j["pattern"]["lines"] = 2;
  j["pattern"]["length_km"] = 20.0;
  j["pattern"]["fly_ties"] = false;
  return j;
}

/// The study on line L1, computed once for the file.
const BiasChangeStudyResult& study() {
  static const BiasChangeStudyResult r = [] {
    BiasChangeStudyConfig cfg;
    cfg.lines = {"L1"};
    return run_bias_change_study(scenario_from_json(small_scenario_json()), cfg);
  }();
  return r;
}

const BiasChangeCase& find_case(BiasChangeKind kind) {
  for (const BiasChangeCase& c : study().cases)
    if (c.kind == kind) return c;
  throw std::runtime_error("case missing");
}

using strapgrav::test::run_cli;

}  // namespace

TEST(BiasChangeStudy, MostOfAStepEndsUpInTheGravityProduct) {
  const BiasChangeCase& step = find_case(BiasChangeKind::kStep);
  EXPECT_EQ(step.line, "L1");
  // The acceptance criterion of issue 4: more than half.
  EXPECT_GT(step.gravity_fraction, 0.5);
  // The change is explained by gravity and bias between them.
  EXPECT_NEAR(step.gravity_fraction + step.bias_fraction, 1.0, 0.15);
  EXPECT_GE(step.bias_fraction, -0.1);
  EXPECT_DOUBLE_EQ(step.change_start_s, 0.5 * (step.line_start_s + step.line_end_s));
  EXPECT_GT(study().mean_step_gravity_fraction, 0.5);
}

TEST(BiasChangeStudy, RampSharesAreMeasuredToo) {
  const BiasChangeCase& ramp = find_case(BiasChangeKind::kRamp);
  EXPECT_DOUBLE_EQ(ramp.change_start_s, ramp.line_start_s);
  EXPECT_DOUBLE_EQ(ramp.change_end_s, ramp.line_end_s);
  EXPECT_TRUE(std::isfinite(ramp.gravity_fraction));
  EXPECT_NEAR(ramp.gravity_fraction + ramp.bias_fraction, 1.0, 0.15);
  EXPECT_GT(ramp.gravity_fraction, 0.0);
  // The series: the low-passed injection rises to about A by the line end.
  ASSERT_FALSE(ramp.series.time_s.empty());
  EXPECT_NEAR(ramp.series.injected.back(), 1.0, 0.15);
  EXPECT_NEAR(ramp.series.injected.front(), 0.0, 0.15);
}

TEST(BiasChangeStudy, TablePlotAndJson) {
  const std::string md = bias_change_markdown(study());
  EXPECT_NE(md.find("| L1 | step |"), std::string::npos) << md;
  EXPECT_NE(md.find("| L1 | ramp |"), std::string::npos) << md;
  const std::string svg = bias_change_svg(study());
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("<polyline"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  const nlohmann::json j = to_json(study());
  EXPECT_EQ(j.at("cases").size(), 2u);
  EXPECT_GT(j.at("mean_step_gravity_fraction").get<double>(), 0.5);
  EXPECT_EQ(j.at("cases")[0].at("series").at("time_s").size(),
            j.at("cases")[0].at("series").at("in_gravity_mgal").size());
}

TEST(BiasChangeStudy, ValidatesItsInput) {
  BiasChangeStudyConfig cfg;
  cfg.amplitude_mgal = 0.0;
  EXPECT_THROW(cfg.validate(), std::invalid_argument);
  cfg = BiasChangeStudyConfig{};
  cfg.axis_b.setZero();
  EXPECT_THROW(cfg.validate(), std::invalid_argument);
  cfg = BiasChangeStudyConfig{};
  cfg.kinds.clear();
  EXPECT_THROW(cfg.validate(), std::invalid_argument);
  EXPECT_EQ(parse_bias_change_kind("Ramp"), BiasChangeKind::kRamp);
  EXPECT_THROW((void)parse_bias_change_kind("pulse"), std::invalid_argument);
  cfg = BiasChangeStudyConfig{};
  cfg.lines = {"L9"};
  EXPECT_THROW((void)run_bias_change_study(scenario_from_json(small_scenario_json()), cfg),
               InputError);
}

TEST(BiasChangeStudy, Cli) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("strapgrav_bias_change_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string scenario = (dir / "scenario.json").string();
  std::ofstream(scenario) << small_scenario_json().dump(2);
  int status = 0;
  const std::string out = run_cli("study bias-changes --scenario " + scenario + " --out " +
                                      (dir / "out").string() + " --lines L2 --kinds step --quiet",
                                  &status);
  ASSERT_EQ(status, 0) << out;
  std::ifstream in(dir / "out" / "bias_changes.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j.at("cases").size(), 1u);
  EXPECT_EQ(j.at("cases")[0].at("line").get<std::string>(), "L2");
  EXPECT_GT(j.at("cases")[0].at("gravity_fraction").get<double>(), 0.5);
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "bias_changes.svg"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "bias_changes.md"));
  (void)run_cli("study bias-changes --scenario " + scenario + " --out " + (dir / "bad").string() +
                    " --kinds pulse",
                &status);
  EXPECT_NE(status, 0);
  std::filesystem::remove_all(dir);
}
