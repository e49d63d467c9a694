// The processing config's documentation as the program prints it
// (process --example-config) and the strict reader's messages.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <unistd.h>
#include <string>

#include "engine/core/error.hpp"
#include "engine/formats/json_reader.hpp"
#include "engine/processing/processing_config.hpp"
#include "engine/processing/processing_config_example.hpp"
#include "tests/unit/test_support.hpp"

namespace strapgrav {
namespace {

// The example parses (with its comments) to exactly the defaults: a crew that
// copies it and changes one value changes only that value.
TEST(ProcessingConfigExample, ParsesToTheDefaults) {
  const nlohmann::json j = parse_json_text(processing_config_example_text(), "example");
  const ProcessingConfig c = processing_config_from_json(j);
  EXPECT_EQ(to_json(c).dump(), to_json(default_processing_config()).dump());
}

// Every key the config knows appears in the example, as a key or in the
// comment of the object it belongs to (the imu overrides, the reference
// element): a key added to the reader without a line here fails.
TEST(ProcessingConfigExample, NamesEveryKey) {
  ProcessingConfig full = default_processing_config();
  full.reference.push_back({});
  full.reference.back().dgn_mgal = 0.0;
  full.reference.back().dge_mgal = 0.0;
  const std::string& text = processing_config_example_text();
  std::function<void(const nlohmann::json&, const std::string&)> walk = [&](const nlohmann::json& j,
                                                                            const std::string& path) {
    if (j.is_array()) {
      for (const auto& e : j) walk(e, path + "[]");
      return;
    }
    if (!j.is_object()) return;
    for (auto it = j.begin(); it != j.end(); ++it) {
      EXPECT_NE(text.find('"' + it.key() + '"'), std::string::npos) << path << "." << it.key();
      walk(it.value(), path + "." + it.key());
    }
  };
  walk(to_json(full), "config");
}

TEST(ProcessingConfig, MisspeltKeyIsNamedWithTheKeyMeant) {
  try {
    (void)processing_config_from_json(nlohmann::json::parse(R"({"filter":{"lenght_s":100}})"));
    FAIL() << "a misspelt key was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "config.filter.lenght_s");
    EXPECT_NE(std::string(e.what()).find("did you mean \"length_s\""), std::string::npos) << e.what();
  }
  try {
    (void)processing_config_from_json(nlohmann::json::parse(R"({"lever_arm":[0,0,1]})"));
    FAIL() << "a misspelt key was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean \"lever_arm_m\""), std::string::npos) << e.what();
  }
  // Nothing near: no suggestion.
  try {
    (void)processing_config_from_json(nlohmann::json::parse(R"({"aircraft":"C208"})"));
    FAIL() << "an unknown key was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).find("did you mean"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unknown field"), std::string::npos) << e.what();
  }
}

}  // namespace

// imu.accel_thermal_residual: unset, the run decides (1 uncalibrated, the
// reference campaign's residual after a thermal calibration); set, it stays;
// it echoes only once resolved, and out of 0…1 it is refused.
TEST(ProcessingConfig, ThermalResidualIsResolvedByTheCalibrationUnlessSet) {
  ProcessingConfig c = processing_config_from_json(nlohmann::json::object());
  EXPECT_TRUE(std::isnan(c.imu.accel_thermal_residual));
  EXPECT_EQ(thermal_residual(c.imu), 1.0);
  EXPECT_FALSE(to_json(c)["imu"].contains("accel_thermal_residual"));
  FilterImuModel calibrated = c.imu;
  resolve_thermal_residual(calibrated, true);
  EXPECT_DOUBLE_EQ(calibrated.accel_thermal_residual, 1.74 / 22.0);
  resolve_thermal_residual(c.imu, false);
  EXPECT_EQ(c.imu.accel_thermal_residual, 1.0);
  ProcessingConfig set = processing_config_from_json(nlohmann::json::parse(R"({"imu": {"accel_thermal_residual": 0.3}})"));
  resolve_thermal_residual(set.imu, true);
  EXPECT_EQ(set.imu.accel_thermal_residual, 0.3);
  EXPECT_EQ(to_json(set)["imu"]["accel_thermal_residual"], 0.3);
  EXPECT_THROW((void)processing_config_from_json(nlohmann::json::parse(R"({"imu": {"accel_thermal_residual": 2}})")),
               InputError);
  // The profile's thermal model is the filter model's.
  EXPECT_FALSE(c.imu.accel_bias_vs_temp[2].empty());
}

}  // namespace strapgrav

namespace strapgrav {

// lines.plan is read relative to the config file's directory, when the config
// is read (a bad plan stops the run before anything is written), and echoed.
TEST(ProcessingConfig, LinePlanIsReadBesideTheConfig) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("strapgrav-cfgplan-" + std::to_string(::getpid()));
  fs::create_directories(dir / "plans");
  std::ofstream(dir / "plans" / "p.csv") << "name,lat1_deg,lon1_deg,lat2_deg,lon2_deg\nL101,50,10,50.2,10\n";
  std::ofstream(dir / "c.json") << R"({"lines": {"plan": "plans/p.csv", "plan_max_cross_track_m": 150}})";
  const ProcessingConfig c = read_processing_config((dir / "c.json").string());
  ASSERT_TRUE(c.line_plan.enabled());
  EXPECT_EQ(c.line_plan.plan.lines.at(0).name, "L101");
  EXPECT_EQ(c.line_plan.max_cross_track_m, 150.0);
  EXPECT_EQ(fs::path(c.line_plan.path), (dir / "plans" / "p.csv").lexically_normal());
  EXPECT_EQ(to_json(c)["lines"]["plan"], c.line_plan.path);
  EXPECT_EQ(processing_config_from_json(to_json(c)).line_plan.plan.lines.size(), 1u);  // the echo reads back
  EXPECT_FALSE(to_json(default_processing_config())["lines"].contains("plan"));

  std::ofstream(dir / "plans" / "p.csv") << "name,lat1_deg,lon1_deg,lat2_deg,lon2_deg\nL101,50,10,50.2,10\nL101,51,10,51.2,10\n";
  std::string e = test::error_of([&] { (void)read_processing_config((dir / "c.json").string()); });
  EXPECT_NE(e.find("c.json: config.lines.plan: "), std::string::npos) << e;
  EXPECT_NE(e.find("p.csv:3: name: 'L101' is planned twice"), std::string::npos) << e;
  std::ofstream(dir / "c.json") << R"({"lines": {"plan": "nowhere.csv"}})";
  e = test::error_of([&] { (void)read_processing_config((dir / "c.json").string()); });
  EXPECT_NE(e.find("config.lines.plan: " + (dir / "nowhere.csv").string() + ": cannot open"), std::string::npos) << e;
  e = test::error_of([&] { (void)processing_config_from_json(nlohmann::json::parse(R"({"lines": {"plan_min_coverage": 2}})")); });
  EXPECT_NE(e.find("config.lines.plan_min_coverage"), std::string::npos) << e;
  fs::remove_all(dir);
}

// imu.accel_cross_coupling_arcsec: unset, the run decides (the class
// figure, √2 × the RMS of the profile's misalignment terms, or the σ of a
// calibration that estimated the non-orthogonality); set, it stays; it echoes
// only once resolved; the ideal profile carries none.
TEST(ProcessingConfig, CrossCouplingSigmaIsResolvedByTheCalibrationUnlessSet) {
  ProcessingConfig c = processing_config_from_json(nlohmann::json::object());
  EXPECT_TRUE(std::isnan(c.imu.accel_cross_coupling_sigma_rad));
  const Eigen::Matrix3d m = imu_profile("navigation-grade").accel.misalignment_rad;
  const double rms = std::sqrt((m.squaredNorm() - m.diagonal().squaredNorm()) / 6.0);
  EXPECT_NEAR(cross_coupling_sigma_rad(c.imu), std::sqrt(2.0) * rms, 1e-15);
  EXPECT_NEAR(cross_coupling_sigma_rad(c.imu) / kArcsec_rad, 10.0, 0.05);
  EXPECT_FALSE(to_json(c)["imu"].contains("accel_cross_coupling_arcsec"));
  FilterImuModel calibrated = c.imu;
  resolve_cross_coupling_sigma(calibrated, 0.3 * kArcsec_rad);
  EXPECT_DOUBLE_EQ(calibrated.accel_cross_coupling_sigma_rad, 0.3 * kArcsec_rad);
  resolve_cross_coupling_sigma(c.imu, kNaN);
  EXPECT_DOUBLE_EQ(c.imu.accel_cross_coupling_sigma_rad, c.imu.accel_cross_coupling_class_rad);
  ProcessingConfig set =
      processing_config_from_json(nlohmann::json::parse(R"({"imu": {"accel_cross_coupling_arcsec": 2.5}})"));
  resolve_cross_coupling_sigma(set.imu, 0.3 * kArcsec_rad);
  EXPECT_DOUBLE_EQ(set.imu.accel_cross_coupling_sigma_rad, 2.5 * kArcsec_rad);
  EXPECT_DOUBLE_EQ(to_json(set)["imu"]["accel_cross_coupling_arcsec"].get<double>(), 2.5);
  EXPECT_THROW((void)processing_config_from_json(nlohmann::json::parse(R"({"imu": {"accel_cross_coupling_arcsec": -1}})")),
               InputError);
  const ProcessingConfig ideal = processing_config_from_json(nlohmann::json::parse(R"({"imu": {"profile": "ideal"}})"));
  EXPECT_EQ(cross_coupling_sigma_rad(ideal.imu), 0.0);
}

}  // namespace strapgrav
