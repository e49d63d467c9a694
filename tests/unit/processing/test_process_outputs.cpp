// The files of a processing run (engine/processing/process_outputs.hpp):
// product.json holds every member of DESIGN.md "Products" (software,
// filter, normal-gravity model, datum and time base, drift correction,
// adjustment, columns, the inputs' SHA-256 as report.json has them), and
// lines.json's vectors are labelled n/e/d.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "engine/earth/earth.hpp"
#include "engine/processing/process_outputs.hpp"

using namespace strapgrav;
namespace fs = std::filesystem;

namespace {

/// A run with a few product rows on one line and a valid closure.
ProcessResult small_run(double start_s) {
  ProcessResult r;
  r.start_s = start_s;
  r.end_s = start_s + 10.0;
  for (int i = 0; i < 10; ++i)
    r.products.rows.push_back({start_s + i, 50.0 + 1e-4 * i, 10.0, 2500.0, "L1", Eigen::Vector3d(1.0, 2.0, 3.0 + i),
                               Eigen::Vector3d(0.5, 0.5, 0.4)});
  LineSummary l{"L1", start_s, start_s + 9.0, 50.0, 10.0, 50.0009, 10.0, 0.0, 0.1, 2500.0,
                Eigen::Vector3d(1.0, 2.0, 7.5), Eigen::Vector3d(1.0, 2.0, 7.8), Eigen::Vector3d(0.5, 0.5, 0.4)};
  r.products.lines.push_back(l);
  r.products.closure.valid = true;
  r.products.closure.closure_mgal = 0.6;
  r.products.closure.duration_h = 3.0;
  r.products.closure.drift_mgal_per_h = 0.2;
  return r;
}

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(std::ifstream(p)); }

nlohmann::json provenance() {
  return {{"software", {{"name", "strapgrav"}, {"version", "1.2.3"}}},
          {"inputs",
           {{{"role", "imu"}, {"file", "f/imu.sgb"}, {"format", "sgb"}, {"sha256", std::string(64, '1')}},
            {{"role", "gnss"}, {"file", "f/gnss.pos"}, {"format", "rtklib-pos"}, {"sha256", std::string(64, '2')}}}}};
}

}  // namespace

TEST(ProcessOutputs, ProductJsonHoldsEveryMemberOfTheContract) {
  const fs::path d = fs::temp_directory_path() / ("strapgrav-pout-" + std::to_string(::getpid()));
  fs::remove_all(d);
  ProcessingConfig cfg = default_processing_config();
  cfg.filter_length_s = 90.0;
  cfg.drift_correction = true;
  write_process_outputs(small_run(1.2e9), cfg, d.string(), provenance());
  const nlohmann::json p = read_json(d / "product.json");
  EXPECT_EQ(p.at("format"), "strapgrav-product");
  EXPECT_EQ(p.at("version"), 1);
  EXPECT_EQ(p.at("software").at("version"), "1.2.3");
  EXPECT_EQ(p.at("filter").at("type"), "gaussian-lowpass");
  EXPECT_EQ(p.at("filter").at("length_s"), 90.0);
  EXPECT_EQ(p.at("filter").at("output_rate_hz"), 1.0);
  EXPECT_EQ(p.at("normal_gravity").at("model"), earth::kNormalGravityModelName);
  EXPECT_NE(p.at("datum").at("height").get<std::string>().find("WGS84 ellipsoidal"), std::string::npos);
  EXPECT_NE(p.at("datum").at("horizontal").get<std::string>().find("WGS84"), std::string::npos);
  EXPECT_EQ(p.at("datum").at("time_base"), "GPS seconds (the IMU file's time base)");
  EXPECT_EQ(p.at("drift_correction").at("applied"), true);
  EXPECT_EQ(p.at("drift_correction").at("drift_mgal_per_h"), 0.2);
  EXPECT_EQ(p.at("adjustment"), nlohmann::json({{"applied", false}}));
  ASSERT_EQ(p.at("columns").size(), 11u);
  for (const auto& c : p.at("columns")) {
    EXPECT_FALSE(c.at("meaning").get<std::string>().empty()) << c;
    if (c.at("name") != "line") {
      EXPECT_FALSE(c.at("unit").get<std::string>().empty()) << c;
    }
  }
  // The inputs are report.json's, not hashed again.
  EXPECT_EQ(p.at("inputs"), read_json(d / "report.json").at("inputs"));
  EXPECT_EQ(p.at("inputs")[1].at("sha256"), std::string(64, '2'));
}

TEST(ProcessOutputs, RawProductOfWeekSecondsWithoutDriftCorrection) {
  const fs::path d = fs::temp_directory_path() / ("strapgrav-pout-raw-" + std::to_string(::getpid()));
  fs::remove_all(d);
  ProcessingConfig cfg = default_processing_config();
  cfg.raw = true;
  ProcessResult r = small_run(345600.0);
  write_process_outputs(r, cfg, d.string());  // no provenance: software and inputs unknown
  const nlohmann::json p = read_json(d / "product.json");
  EXPECT_EQ(p.at("filter").at("type"), "none");
  EXPECT_EQ(p.at("datum").at("time_base"), "GPS seconds of week (the IMU file's time base)");
  EXPECT_EQ(p.at("drift_correction").at("applied"), false);
  EXPECT_TRUE(p.at("software").is_null());
  EXPECT_TRUE(p.at("inputs").is_null());
}

TEST(ProcessOutputs, LinesJsonVectorsAreLabelled) {
  const fs::path d = fs::temp_directory_path() / ("strapgrav-pout-lines-" + std::to_string(::getpid()));
  fs::remove_all(d);
  write_process_outputs(small_run(1.2e9), default_processing_config(), d.string(), provenance());
  const nlohmann::json l = read_json(d / "lines.json").at("lines").at(0);
  EXPECT_EQ(l.at("mean_dg_mgal"), nlohmann::json({{"n", 1.0}, {"e", 2.0}, {"d", 7.5}}));
  EXPECT_EQ(l.at("rms_dg_mgal").at("d"), 7.8);
  EXPECT_EQ(l.at("mean_sigma_mgal").at("e"), 0.5);
  // report.json repeats the lines in the same form.
  EXPECT_EQ(read_json(d / "report.json").at("lines").at(0).at("mean_dg_mgal").at("d"), 7.5);
}

// The product's warnings reach report.json (all of them; the service's job
// result stores report.json and closure.json as written), closure.json
// (the closure's own) and the stderr text of `process`.
TEST(ProcessOutputs, WarningsReachReportClosureAndStderr) {
  ProcessResult r = small_run(1000.0);
  r.warnings.push_back({"closure_exceeds_sigma", "the error of closure 0.60 mGal ...", {{"closure_mgal", 0.6}}});
  r.warnings.push_back({"sigma_dominated_by_thermal_drift", "the vertical sigma ...", {{"thermal_sigma_rms_mgal", 5.0}}});
  const nlohmann::json report = process_report(r, default_processing_config());
  ASSERT_EQ(report["warnings"].size(), 2u);
  EXPECT_EQ(report["warnings"][0]["code"], "closure_exceeds_sigma");
  EXPECT_EQ(report["warnings"][0]["figures"]["closure_mgal"], 0.6);
  const nlohmann::json closure = closure_json(r);
  ASSERT_EQ(closure["warnings"].size(), 1u);
  EXPECT_EQ(closure["warnings"][0]["code"], "closure_exceeds_sigma");
  const std::string text = process_warnings_text(r);
  EXPECT_NE(text.find("warning: the error of closure 0.60 mGal ... [closure_exceeds_sigma]\n"), std::string::npos) << text;
  r.warnings.clear();
  EXPECT_TRUE(process_report(r, default_processing_config())["warnings"].empty());
  EXPECT_TRUE(closure_json(r)["warnings"].empty());
  EXPECT_TRUE(process_warnings_text(r).empty());
}
