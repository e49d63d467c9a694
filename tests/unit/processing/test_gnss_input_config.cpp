// The processing config's GNSS input keys (issue 12): gnss.columns,
// gnss.delimiter, gnss.time_offset_s and gnss.time_offset_check parsed,
// refused naming the field, echoed by to_json; and `strapgrav process` on a
// GNSS export with other column names giving the standard file's product.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>

#include "engine/core/error.hpp"
#include "engine/formats/json_reader.hpp"
#include "engine/processing/processing_config.hpp"
#include "tests/unit/cli_runner.hpp"

using namespace strapgrav;
namespace fs = std::filesystem;

namespace {

std::string error_of(const nlohmann::json& j) {
  try {
    (void)processing_config_from_json(j);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string text_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(GnssInputConfig, KeysParseAndRoundTripThroughTheReport) {
  const nlohmann::json j = parse_json_text(R"({"gnss": {"time_offset_s": 18, "time_offset_check": false,
      "columns": {"time_s": "GPSTime", "h_m": "H-Ell"}, "delimiter": ";"}})", "config");
  const ProcessingConfig c = processing_config_from_json(j);
  EXPECT_EQ(c.gnss_time_offset_s, 18.0);
  EXPECT_FALSE(c.gnss_time_offset_check);
  EXPECT_EQ(c.gnss_csv.file_column("time_s"), "GPSTime");
  EXPECT_EQ(c.gnss_csv.delimiter, ';');
  // to_json (report.json's "config") parses back to the same config.
  const ProcessingConfig back = processing_config_from_json(to_json(c));
  EXPECT_EQ(back.gnss_time_offset_s, 18.0);
  EXPECT_FALSE(back.gnss_time_offset_check);
  EXPECT_EQ(back.gnss_csv.columns, c.gnss_csv.columns);
  EXPECT_EQ(back.gnss_csv.delimiter, ';');
  // The defaults: no offset, checked, gnss.csv's own names.
  const ProcessingConfig d = default_processing_config();
  EXPECT_EQ(d.gnss_time_offset_s, 0.0);
  EXPECT_TRUE(d.gnss_time_offset_check);
  EXPECT_TRUE(d.gnss_csv.is_default());
  EXPECT_TRUE(processing_config_from_json(to_json(d)).gnss_csv.is_default());

  EXPECT_NE(error_of({{"gnss", {{"columns", {{"tme_s", "T"}}}}}}).find("config.gnss.columns.tme_s: unknown GNSS column; did you mean \"time_s\""),
            std::string::npos);
  EXPECT_NE(error_of({{"gnss", {{"time_offset_s", 1e6}}}}).find("config.gnss.time_offset_s"), std::string::npos);
  EXPECT_NE(error_of({{"gnss", {{"time_ofset_s", 18}}}}).find("config.gnss.time_ofset_s: unknown field"),
            std::string::npos);
}

// A GrafNav-like export (other names, tab separated) of the simulated
// flight's gnss.csv, processed with the column map: gravity.csv byte for
// byte the standard file's. A mapped column the file lacks is refused naming
// the config field and the file.
TEST(GnssInputConfig, AnExportWithAColumnMapGivesTheStandardProduct) {
  const fs::path d = fs::temp_directory_path() / ("strapgrav-gic-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "scenario.json") << R"({"name": "column map", "seed": 9, "imu_rate_hz": 100,
    "airport": {"static_pre_s": 300, "static_post_s": 300, "taxi_m": 300},
    "pattern": {"start_lat_deg": 50.03, "start_lon_deg": 10.03, "lines": 2, "length_km": 15, "spacing_km": 5,
                "ties": 0, "altitude_m": 1500},
    "turbulence": {"vertical_accel_rms_mps2": 0.3, "roll_rms_deg": 1.0, "pitch_rms_deg": 0.4},
    "gravity_field": {"origin_lat_deg": 50.1, "origin_lon_deg": 10.1, "extent_km": 60}})";
  int status = 0;
  const std::string sim = (d / "sim").string();
  std::string out = test::run_cli("simulate --scenario " + (d / "scenario.json").string() + " --out " + sim + " --quiet",
                                  &status);
  ASSERT_EQ(status, 0) << out;

  // The export: the same numbers, renamed columns, tabs.
  const std::string standard = text_of(sim + "/gnss.csv");
  const std::size_t eol = standard.find('\n');
  std::string body = standard.substr(eol);
  for (char& c : body)
    if (c == ',') c = '\t';
  std::ofstream(d / "export.txt")
      << "GPSTime\tLatitude\tLongitude\tH-Ell\tVNorth\tVEast\tVDown\tSDNorth\tSDEast\tSDHeight\tSDVN\tSDVE\tSDVD"
      << body;
  nlohmann::json cfg = read_json_file(sim + "/config.json");
  cfg["gnss"]["columns"] = {{"time_s", "GPSTime"}, {"lat_deg", "Latitude"}, {"lon_deg", "Longitude"},
                            {"h_m", "H-Ell"},      {"vn_mps", "VNorth"},    {"ve_mps", "VEast"},
                            {"vd_mps", "VDown"},   {"sn_m", "SDNorth"},     {"se_m", "SDEast"},
                            {"sd_m", "SDHeight"},  {"svn_mps", "SDVN"},     {"sve_mps", "SDVE"},
                            {"svd_mps", "SDVD"}};
  cfg["gnss"]["delimiter"] = "tab";
  std::ofstream(d / "mapped.json") << cfg.dump(2);
  cfg["gnss"]["columns"]["h_m"] = "Height";
  std::ofstream(d / "wrong.json") << cfg.dump(2);

  auto process = [&](const std::string& gnss, const std::string& config, const std::string& name) {
    return test::run_cli("process --imu " + sim + "/imu.csv --gnss " + gnss + " --config " + config +
                             " --quiet --out " + (d / name).string(),
                         &status);
  };
  out = process(sim + "/gnss.csv", sim + "/config.json", "standard");
  ASSERT_EQ(status, 0) << out;
  out = process((d / "export.txt").string(), (d / "mapped.json").string(), "mapped");
  ASSERT_EQ(status, 0) << out;
  const std::string a = text_of(d / "standard" / "gravity.csv"), b = text_of(d / "mapped" / "gravity.csv");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "gravity.csv differs between the standard file and the mapped export";
  std::ifstream rin(d / "mapped" / "report.json");
  const nlohmann::json report = nlohmann::json::parse(rin);
  EXPECT_EQ(report.at("config").at("gnss").at("columns").at("h_m"), "H-Ell");
  EXPECT_EQ(report.at("inputs").at(1).at("format"), "csv");

  out = process((d / "export.txt").string(), (d / "wrong.json").string(), "wrong");
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find((d / "export.txt").string()), std::string::npos) << out;
  EXPECT_NE(out.find("'Height'"), std::string::npos) << out;
  EXPECT_NE(out.find("config gnss.columns.h_m"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(d / "wrong" / "gravity.csv"));
  // The standard file with the map configured: the map's names are missing.
  out = process(sim + "/gnss.csv", (d / "mapped.json").string(), "unmapped");
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("config gnss.columns.time_s"), std::string::npos) << out;
  fs::remove_all(d);
}
