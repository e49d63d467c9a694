// `strapgrav export` (server/cli/cmd_export.cpp) run as an executable: each
// format written where DESIGN.md says and checked by the independent
// readers of tests/unit/product_checks.hpp; an older product without
// product.json; bad input refused in one line without leaving output.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>

#include "engine/formats/gravity_csv.hpp"
#include "engine/formats/product_metadata.hpp"
#include "tests/unit/cli_runner.hpp"
#include "tests/unit/product_checks.hpp"
#include "tests/unit/test_support.hpp"

using strapgrav::test::file_bytes;

using namespace strapgrav;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& what) {
  const fs::path d = fs::temp_directory_path() / ("strapgrav-xcli-" + what + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// A product directory DIR/NAME: gravity.csv with a line and a tie, and
/// (with_metadata) product.json and lines.json.
fs::path make_product(const fs::path& dir, const std::string& name, bool with_metadata) {
  const fs::path p = dir / name;
  fs::create_directories(p);
  std::vector<ProductRow> rows;
  double t = 1.3e9;
  for (const char* id : {"", "L7", "", "T2", ""})
    for (int i = 0; i < 30; ++i, t += 1.0)
      rows.push_back({t, -33.4 + 1e-4 * i, -70.6 + 2e-4 * i, 3000.0 + i, id, Eigen::Vector3d(0.1, 0.2, 5.0 + 0.1 * i),
                      Eigen::Vector3d(0.3, 0.3, 0.25)});
  write_gravity_csv(rows, (p / "gravity.csv").string());
  if (with_metadata) {
    ProductMetadata m;
    m.from_file = true;
    m.software_name = "strapgrav";
    m.software_version = "0.0.1";
    m.filter_type = "gaussian-lowpass";
    m.filter_length_s = 120.0;
    m.output_rate_hz = 1.0;
    m.normal_gravity = "WGS84";
    m.horizontal_datum = "WGS84";
    m.height_datum = "WGS84 ellipsoidal height, m";
    m.time_base = "GPS seconds";
    m.drift_correction = false;
    m.adjustment = ProductAdjustment{};
    m.inputs = std::vector<ProductInput>{{"imu", "imu.csv", "csv", std::string(64, 'c')}};
    write_product_metadata(m, p.string());
    std::ofstream(p / "lines.json") << R"({"lines":[{"id":"L7","heading_deg":60.0,"length_km":0.8}]})";
  }
  return p;
}


std::size_t lines_of(const std::string& s) {
  std::size_t n = 0;
  for (char c : s) n += c == '\n' ? 1 : 0;
  return n;
}

std::size_t files_in(const fs::path& d) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++n;
  return n;
}

}  // namespace

TEST(ExportCli, XyzByDefaultBesideTheProductReadsBackIndependently) {
  const fs::path p = make_product(temp_dir("xyz"), "day3", true);
  int status = 0;
  const std::string out = test::run_cli("export --product " + p.string() + " --format xyz", &status);
  ASSERT_EQ(status, 0) << out;
  ASSERT_TRUE(fs::exists(p / "gravity.xyz")) << out;
  EXPECT_EQ(out.find("unknown"), std::string::npos) << out;
  const std::string parsed =
      test::run_python(test::kXyzReaderPy, (p / "gravity.xyz").string() + " " + (p / "gravity.csv").string(), &status);
  ASSERT_EQ(status, 0) << parsed;
  const nlohmann::json r = nlohmann::json::parse(parsed);
  EXPECT_EQ(r.at("sections"), nlohmann::json::parse(R"([["LINE","L7",30],["TIE","T2",30]])"));
  EXPECT_EQ(r.at("meta").at("flight")[0], "day3");
  EXPECT_EQ(r.at("meta").at("software")[0], "strapgrav 0.0.1");
}

TEST(ExportCli, GeoJsonValidatesAndStdoutCarriesOnlyTheData) {
  const fs::path d = temp_dir("geojson");
  const fs::path p = make_product(d, "day4", true);
  int status = 0;
  std::string out = test::run_cli("export --product " + p.string() + " --format geojson --out " +
                                      (d / "x.geojson").string(),
                                  &status);
  ASSERT_EQ(status, 0) << out;
  const std::string verdict = test::run_python(
      test::kGeoJsonValidatorPy, test::geojson_schema_path() + " " + (d / "x.geojson").string(), &status);
  EXPECT_EQ(status, 0) << verdict;
  EXPECT_EQ(verdict, "valid 2\n");
  const nlohmann::json g = nlohmann::json::parse(file_bytes(d / "x.geojson"));
  EXPECT_EQ(g.at("features")[0].at("properties").at("statistics").at("heading_deg"), 60.0);  // from lines.json
  EXPECT_EQ(g.at("features")[0].at("properties").at("flight"), "day4");

  // --out -: the document on stdout (a run_cli merges stderr, so nothing else may be printed).
  out = test::run_cli("export --product " + p.string() + " --format geojson --out -", &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_EQ(nlohmann::json::parse(out), g);
  EXPECT_FALSE(fs::exists(p / "gravity.geojson"));
}

TEST(ExportCli, CsvIsGravityCsvItself) {
  const fs::path d = temp_dir("csv");
  const fs::path p = make_product(d, "day5", true);
  int status = 0;
  std::string out = test::run_cli("export --product " + p.string() + " --out " + (d / "copy.csv").string(), &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_EQ(file_bytes(d / "copy.csv"), file_bytes(p / "gravity.csv"));
  EXPECT_EQ(file_bytes(p / "gravity.csv").find('/'), std::string::npos);  // plain CSV, no comment header
  out = test::run_cli("export --product " + p.string(), &status);  // default: DIR/gravity.csv, nothing to write
  EXPECT_EQ(status, 0) << out;
  EXPECT_NE(out.find("is the CSV export already"), std::string::npos) << out;
}

TEST(ExportCli, AnOlderProductWithoutProductJsonSaysWhatIsUnknown) {
  const fs::path p = make_product(temp_dir("old"), "old", false);
  int status = 0;
  const std::string out = test::run_cli("export --product " + p.string() + " --format xyz", &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("has no product.json: unknown metadata: software filter normal_gravity datum drift_correction "
                     "adjustment inputs"),
            std::string::npos)
      << out;
  const std::string xyz = file_bytes(p / "gravity.xyz");
  EXPECT_NE(xyz.find("/ metadata: none (no product.json"), std::string::npos);
  EXPECT_NE(xyz.find("/ normal_gravity: unknown\n"), std::string::npos);
  const std::string parsed =
      test::run_python(test::kXyzReaderPy, (p / "gravity.xyz").string() + " " + (p / "gravity.csv").string(), &status);
  EXPECT_EQ(status, 0) << parsed;
}

TEST(ExportCli, BadInputIsRefusedInOneLineWithoutOutput) {
  const fs::path d = temp_dir("bad");
  const fs::path empty = d / "empty";
  fs::create_directories(empty);
  int status = 0;
  std::string out = test::run_cli("export --product " + empty.string() + " --format xyz", &status);
  EXPECT_NE(status, 0);
  EXPECT_EQ(lines_of(out), 1u) << out;
  EXPECT_NE(out.find((empty / "gravity.csv").string()), std::string::npos) << out;
  EXPECT_EQ(files_in(empty), 0u);

  const fs::path p = make_product(d, "day6", true);
  std::ofstream(d / "keep.txt") << "earlier export";
  out = test::run_cli("export --product " + p.string() + " --format shp --out " + (d / "keep.txt").string(), &status);
  EXPECT_NE(status, 0);
  EXPECT_EQ(lines_of(out), 1u) << out;
  EXPECT_NE(out.find("--format"), std::string::npos) << out;
  EXPECT_EQ(file_bytes(d / "keep.txt"), "earlier export");

  // A malformed row: the error names the file and line, the earlier file stays, no temporary is left.
  std::ofstream(p / "gravity.csv", std::ios::app) << "1.3e9,x,1,2,L7,1,2,3,4,5,6\n";
  const std::size_t before = files_in(d);
  out = test::run_cli("export --product " + p.string() + " --format geojson --out " + (d / "keep.txt").string(),
                      &status);
  EXPECT_NE(status, 0);
  EXPECT_EQ(lines_of(out), 1u) << out;
  EXPECT_NE(out.find("gravity.csv:152"), std::string::npos) << out;
  EXPECT_EQ(file_bytes(d / "keep.txt"), "earlier export");
  EXPECT_EQ(files_in(d), before);
}

TEST(ExportCli, ProcessedFlightExportsWithItsProductJson) {
  // A simulated flight through `process` and `export`: product.json beside
  // gravity.csv names the run's software and inputs, and both exports of the
  // real product pass the independent readers (≈ 8 s: simulation and processing).
  const fs::path d = temp_dir("flight");
  int status = 0;
  std::string out = test::run_cli("simulate --scenario " + std::string(STRAPGRAV_SOURCE_DIR) +
                                      "/tests/data/short_survey.json --out " + (d / "sim").string() + " --quiet",
                                  &status);
  ASSERT_EQ(status, 0) << out;
  const fs::path p = d / "flight1";
  out = test::run_cli("process --imu " + (d / "sim" / "imu.csv").string() + " --gnss " + (d / "sim" / "gnss.csv").string() +
                          " --config " + (d / "sim" / "config.json").string() + " --quiet --out " + p.string(),
                      &status);
  ASSERT_EQ(status, 0) << out;
  const nlohmann::json product = nlohmann::json::parse(file_bytes(p / "product.json"));
  const nlohmann::json report = nlohmann::json::parse(file_bytes(p / "report.json"));
  EXPECT_EQ(product.at("software"), report.at("software"));
  EXPECT_EQ(product.at("inputs"), report.at("inputs"));
  EXPECT_EQ(product.at("filter").at("length_s"), report.at("config").at("filter").at("length_s"));
  EXPECT_TRUE(product.at("drift_correction").is_object());
  EXPECT_EQ(product.at("adjustment").at("applied"), false);

  out = test::run_cli("export --product " + p.string() + " --format xyz", &status);
  ASSERT_EQ(status, 0) << out;
  std::string parsed =
      test::run_python(test::kXyzReaderPy, (p / "gravity.xyz").string() + " " + (p / "gravity.csv").string(), &status);
  ASSERT_EQ(status, 0) << parsed;
  const nlohmann::json r = nlohmann::json::parse(parsed);
  EXPECT_EQ(r.at("sections").size(), nlohmann::json::parse(file_bytes(p / "lines.json")).at("lines").size());
  EXPECT_GT(r.at("rows").get<int>(), 1000);
  EXPECT_EQ(r.at("meta").at("software")[0], "strapgrav " + report.at("software").at("version").get<std::string>());

  out = test::run_cli("export --product " + p.string() + " --format geojson", &status);
  ASSERT_EQ(status, 0) << out;
  parsed = test::run_python(test::kGeoJsonValidatorPy,
                            test::geojson_schema_path() + " " + (p / "gravity.geojson").string(), &status);
  EXPECT_EQ(status, 0) << parsed;
  const nlohmann::json g = nlohmann::json::parse(file_bytes(p / "gravity.geojson"));
  const nlohmann::json lines = nlohmann::json::parse(file_bytes(p / "lines.json")).at("lines");
  ASSERT_EQ(g.at("features").size(), lines.size());
  EXPECT_EQ(g.at("features")[0].at("properties").at("statistics"), lines[0]);
  fs::remove_all(d);
}
