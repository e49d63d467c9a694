// The product exports (engine/formats/product_xyz.hpp, product_geojson.hpp)
// and product.json (product_metadata.hpp), checked by independent readers:
// the Geosoft XYZ parsed by a Python reader against gravity.csv, the
// GeoJSON validated with Python's json + jsonschema against an RFC 7946
// schema (tests/data/geojson), which must also catch broken documents.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>

#include "engine/core/error.hpp"
#include "engine/earth/earth.hpp"
#include "engine/formats/atomic_file.hpp"
#include "engine/formats/gravity_csv.hpp"
#include "engine/formats/product_geojson.hpp"
#include "engine/formats/product_metadata.hpp"
#include "engine/formats/product_xyz.hpp"
#include "tests/unit/product_checks.hpp"

using namespace strapgrav;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& what) {
  const fs::path d = fs::temp_directory_path() / ("strapgrav-pexp-" + what + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// A product in western Canada (longitude −105°, so that a swapped
/// position has a latitude beyond ±90°): turns off the lines, lines
/// `ids` of `n` rows, some values missing (NaN) on the second line.
std::vector<ProductRow> product_rows(const std::vector<std::string>& ids, int n = 50) {
  std::vector<ProductRow> rows;
  double t = 312000.0;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    for (int i = 0; i < 7; ++i, t += 1.0)
      rows.push_back({t, 50.2, -105.3, 2400.123, "", Eigen::Vector3d(0.5, -0.25, 3.0), Eigen::Vector3d(1, 1, 1)});
    for (int i = 0; i < n; ++i, t += 1.0) {
      const double lat = 50.0 + 0.001234567891 * i + 0.01 * static_cast<double>(k);
      const double lon = -105.0 - 0.000987654321 * i;
      Eigen::Vector3d dg(1.23456 * std::sin(i * 0.1), -2.5 + 0.01 * i, 12.0 + 3.0 * std::cos(i * 0.2 + static_cast<double>(k)));
      if (k == 1 && i % 10 == 3) dg.z() = kNaN;
      rows.push_back({t, lat, lon, 2500.0 + 0.1234 * i, ids[k], dg, Eigen::Vector3d(0.51, 0.52, 0.4 + 0.001 * i)});
    }
  }
  return rows;
}

ProductMetadata sample_metadata() {
  ProductMetadata m;
  m.from_file = true;
  m.software_name = "strapgrav";
  m.software_version = "9.8.7";
  m.filter_type = "gaussian-lowpass";
  m.filter_length_s = 90.0;
  m.output_rate_hz = 1.0;
  m.normal_gravity = earth::kNormalGravityModelName;
  m.horizontal_datum = "WGS84 geodetic latitude and longitude, degrees";
  m.height_datum = "WGS84 ellipsoidal height, m";
  m.time_base = "GPS seconds of week (the IMU file's time base)";
  m.drift_correction = true;
  m.drift_mgal_per_h = 0.125;
  m.adjustment = ProductAdjustment{};
  m.inputs = std::vector<ProductInput>{{"imu", "a/imu.csv", "csv", std::string(64, 'a')},
                                       {"gnss", "a/gnss.pos", "rtklib-pos", std::string(64, 'b')}};
  return m;
}

std::string write_text(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p.string();
}

/// Runs the Python XYZ reader on the files; the parsed summary.
nlohmann::json read_xyz_independently(const std::string& xyz, const std::string& csv) {
  int status = 0;
  const std::string out = test::run_python(test::kXyzReaderPy, xyz + " " + csv, &status);
  EXPECT_EQ(status, 0) << out;
  if (status != 0) return nullptr;
  return nlohmann::json::parse(out);
}

/// "valid N" or "invalid: …" from the jsonschema validation; *ok its verdict.
std::string validate_geojson(const fs::path& dir, const nlohmann::json& doc, bool* ok) {
  const std::string file = write_text(dir / "doc.geojson", doc.dump());
  int status = 0;
  const std::string out = test::run_python(test::kGeoJsonValidatorPy, test::geojson_schema_path() + " " + file, &status);
  *ok = status == 0;
  return out;
}

}  // namespace

TEST(ProductExport, XyzParsesInAnIndependentReaderAndMatchesGravityCsv) {
  const fs::path d = temp_dir("xyz");
  const auto rows = product_rows({"L1", "L2", "T1"});
  write_gravity_csv(rows, (d / "gravity.csv").string());
  const std::string xyz = write_text(d / "gravity.xyz", product_xyz(rows, sample_metadata(), "day1"));
  const nlohmann::json r = read_xyz_independently(xyz, (d / "gravity.csv").string());
  ASSERT_FALSE(r.is_null());
  EXPECT_EQ(r.at("columns"), nlohmann::json(xyz_columns()));
  EXPECT_EQ(r.at("sections"), nlohmann::json::parse(R"([["LINE","L1",50],["LINE","L2",50],["TIE","T1",50]])"));
  EXPECT_EQ(r.at("rows"), 150);
  EXPECT_EQ(r.at("off_line_rows"), 21);
  EXPECT_EQ(r.at("dummies"), 5);  // the NaN δg_D of L2
  // The header carries the metadata and says how many rows were left out.
  const auto& meta = r.at("meta");
  EXPECT_EQ(meta.at("software")[0], "strapgrav 9.8.7");
  EXPECT_NE(meta.at("filter")[0].get<std::string>().find("length 90 s"), std::string::npos);
  EXPECT_EQ(meta.at("normal_gravity")[0], earth::kNormalGravityModelName);
  EXPECT_NE(meta.at("height_datum")[0].get<std::string>().find("ellipsoidal"), std::string::npos);
  EXPECT_NE(meta.at("drift_correction")[0].get<std::string>().find("0.125 mGal/h removed"), std::string::npos);
  EXPECT_EQ(meta.at("adjustment")[0], "none");
  EXPECT_EQ(meta.at("input").size(), 2u);
  EXPECT_NE(meta.at("input")[0].get<std::string>().find(std::string(64, 'a')), std::string::npos);
  EXPECT_EQ(meta.at("rows off the lines left out")[0], "21");
  EXPECT_EQ(meta.count("unknown_metadata"), 0u);
}

TEST(ProductExport, XyzOfLNumberedLinesHasOnlyLineSections) {
  const fs::path d = temp_dir("xyzl");
  const auto rows = product_rows({"L101", "L102", "L103"}, 5);
  write_gravity_csv(rows, (d / "gravity.csv").string());
  const std::string text = product_xyz(rows, sample_metadata(), "f");
  EXPECT_EQ(text.find("\nTIE "), std::string::npos);
  EXPECT_NE(text.find("\nLINE L103\n"), std::string::npos);
  // Degrees with 9 decimals, negative longitudes included.
  EXPECT_NE(text.find(" -105.000987654 "), std::string::npos) << text.substr(0, 3000);
  const nlohmann::json r = read_xyz_independently(write_text(d / "g.xyz", text), (d / "gravity.csv").string());
  ASSERT_FALSE(r.is_null());
  EXPECT_EQ(r.at("rows"), 15);
}

TEST(ProductExport, XyzReaderCatchesAWrongValue) {
  // The independent reader must be able to fail: one digit changed.
  const fs::path d = temp_dir("xyzbad");
  const auto rows = product_rows({"L1"}, 5);
  write_gravity_csv(rows, (d / "gravity.csv").string());
  std::string text = product_xyz(rows, sample_metadata(), "f");
  const std::size_t at = text.find("\nLINE L1\n") + 9;
  text[at] = text[at] == '9' ? '8' : static_cast<char>(text[at] + 1);
  int status = 0;
  const std::string out =
      test::run_python(test::kXyzReaderPy, write_text(d / "g.xyz", text) + " " + (d / "gravity.csv").string(), &status);
  EXPECT_NE(status, 0) << out;
  EXPECT_NE(out.find("time_s"), std::string::npos) << out;
}

TEST(ProductExport, GeoJsonValidatesAgainstTheRfc7946Schema) {
  const fs::path d = temp_dir("geojson");
  const auto rows = product_rows({"L1", "L2", "T1"});
  const nlohmann::json lines = {{"lines", {{{"id", "L1"}, {"heading_deg", 91.5}, {"length_km", 4.2}}}}};
  const nlohmann::json g = product_geojson(rows, sample_metadata(), "day1", lines);
  bool ok = false;
  const std::string verdict = validate_geojson(d, g, &ok);
  EXPECT_TRUE(ok) << verdict;
  EXPECT_EQ(verdict, "valid 3\n");
  ASSERT_EQ(g.at("features").size(), 3u);
  // RFC 7946 axis order: [lon, lat, h] of the first row on the line.
  const nlohmann::json& f0 = g.at("features")[0];
  const ProductRow& first = rows[7];
  EXPECT_EQ(f0.at("geometry").at("coordinates")[0], nlohmann::json({first.lon_deg, first.lat_deg, first.h_m}));
  EXPECT_EQ(f0.at("geometry").at("coordinates").size(), 50u);
  const auto& p0 = f0.at("properties");
  EXPECT_EQ(p0.at("line"), "L1");
  EXPECT_EQ(p0.at("flight"), "day1");
  EXPECT_EQ(p0.at("kind"), "line");
  EXPECT_EQ(p0.at("statistics_source"), "lines.json");
  EXPECT_EQ(p0.at("statistics").at("heading_deg"), 91.5);
  EXPECT_EQ(p0.at("dgd_mgal").size(), 50u);
  // L2 has no lines.json entry: statistics from its rows, over the values present.
  const auto& p1 = g.at("features")[1].at("properties");
  EXPECT_EQ(p1.at("statistics_source"), "gravity.csv");
  double sum = 0.0;
  int n = 0;
  for (const ProductRow& r : rows)
    if (r.line == "L2" && std::isfinite(r.dg_mgal.z())) sum += r.dg_mgal.z(), ++n;
  EXPECT_NEAR(p1.at("statistics").at("mean_dg_mgal").at("d").get<double>(), sum / n, 1e-12);
  EXPECT_TRUE(p1.at("dgd_mgal")[3].is_null());
  EXPECT_EQ(g.at("features")[2].at("properties").at("kind"), "tie");
  // The metadata is the collection's foreign member.
  EXPECT_EQ(g.at("strapgrav").at("software").at("version"), "9.8.7");
  EXPECT_EQ(g.at("strapgrav").at("unknown_metadata"), nlohmann::json::array());
  EXPECT_FALSE(g.contains("properties"));
}

TEST(ProductExport, SchemaCatchesSwappedPositionsAndOnePositionLineStrings) {
  const fs::path d = temp_dir("geojsonbad");
  const nlohmann::json good = product_geojson(product_rows({"L1", "L2"}), sample_metadata(), "f", nullptr);
  bool ok = false;
  ASSERT_TRUE((validate_geojson(d, good, &ok), ok));

  nlohmann::json swapped = good;
  for (auto& p : swapped["features"][1]["geometry"]["coordinates"]) std::swap(p[0], p[1]);
  std::string verdict = validate_geojson(d, swapped, &ok);
  EXPECT_FALSE(ok) << verdict;
  EXPECT_NE(verdict.find("-105"), std::string::npos) << verdict;  // the latitude out of range

  nlohmann::json one = good;
  auto& c = one["features"][0]["geometry"]["coordinates"];
  c.erase(c.begin() + 1, c.end());
  verdict = validate_geojson(d, one, &ok);
  EXPECT_FALSE(ok) << verdict;

  nlohmann::json four = good;
  four["features"][0]["geometry"]["coordinates"][0].push_back(1.0);
  EXPECT_FALSE((validate_geojson(d, four, &ok), ok));

  nlohmann::json props = good;
  props["properties"] = {{"a", 1}};  // RFC 7946 §7.1: not on a FeatureCollection
  EXPECT_FALSE((validate_geojson(d, props, &ok), ok));
}

TEST(ProductExport, ALineWithOnePositionGetsANullGeometry) {
  auto rows = product_rows({"L1"}, 1);
  const nlohmann::json g = product_geojson(rows, sample_metadata(), "f", nullptr);
  ASSERT_EQ(g.at("features").size(), 1u);
  EXPECT_TRUE(g.at("features")[0].at("geometry").is_null());
  bool ok = false;
  EXPECT_TRUE((validate_geojson(temp_dir("geojson1"), g, &ok), ok));
}

TEST(ProductMetadata, RoundTripsThroughProductJson) {
  const fs::path d = temp_dir("meta");
  const ProductMetadata m = sample_metadata();
  write_product_metadata(m, d.string());
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(d / "product.json"));
  EXPECT_EQ(j.at("format"), "strapgrav-product");
  EXPECT_EQ(j.at("version"), 1);
  EXPECT_EQ(j.at("columns").size(), 11u);
  EXPECT_EQ(j.at("columns")[7].at("name"), "dgd_mgal");
  EXPECT_EQ(j.at("columns")[7].at("unit"), "mGal");
  const ProductMetadata back = read_product_metadata(d.string());
  EXPECT_EQ(to_json(back), to_json(m));
  EXPECT_TRUE(unknown_metadata(back).empty());
}

TEST(ProductMetadata, RefusesAnotherFormatOrVersionNamingTheMember) {
  nlohmann::json j = to_json(sample_metadata());
  j["version"] = 2;
  try {
    (void)product_metadata_from_json(j, "p/product.json");
    FAIL() << "version 2 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "p/product.json.version");
  }
  j["version"] = 1;
  j["format"] = "something-else";
  EXPECT_THROW((void)product_metadata_from_json(j, "p"), InputError);
  j["format"] = "strapgrav-product";
  j["filter"]["length_s"] = "long";
  EXPECT_THROW((void)product_metadata_from_json(j, "p"), InputError);
}

TEST(ProductMetadata, AProductWithoutProductJsonHasItsMetadataUnknown) {
  const fs::path d = temp_dir("old");
  const ProductMetadata m = read_product_metadata(d.string());
  EXPECT_FALSE(m.from_file);
  EXPECT_EQ(unknown_metadata(m), (std::vector<std::string>{"software", "filter", "normal_gravity", "datum",
                                                           "drift_correction", "adjustment", "inputs"}));
  EXPECT_EQ(m.columns.size(), 11u);  // gravity.csv's contract
  const std::string xyz = product_xyz(product_rows({"L1"}, 3), m, "old");
  EXPECT_NE(xyz.find("/ software: unknown\n"), std::string::npos) << xyz;
  EXPECT_NE(xyz.find("/ unknown_metadata: software filter normal_gravity datum drift_correction adjustment inputs\n"),
            std::string::npos)
      << xyz;
  const nlohmann::json g = product_geojson(product_rows({"L1"}, 3), m, "old", nullptr);
  EXPECT_TRUE(g.at("strapgrav").at("software").is_null());
  EXPECT_TRUE(g.at("strapgrav").at("metadata_source").is_null());
  EXPECT_EQ(g.at("strapgrav").at("unknown_metadata").size(), 7u);
}

TEST(AtomicFile, WritesWholeAndLeavesNoTemporary) {
  const fs::path d = temp_dir("atomic");
  const std::string p = (d / "out.txt").string();
  write_text(p, "old");
  write_file_atomically(p, "new content\n");
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  EXPECT_EQ(s.str(), "new content\n");
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++files;
  EXPECT_EQ(files, 1u);
  EXPECT_THROW(write_file_atomically((d / "no-such-dir" / "x").string(), "x"), InputError);
  EXPECT_FALSE(fs::exists(d / "no-such-dir"));
}

TEST(ProductExport, XyzOfLNumberedLinesReadsInGmt) {
  // GMT as a second independent reader (Debian gmt, deploy/install-deps.sh):
  // `/` as its header marker and the L of "LINE" as its segment marker (it
  // writes the headers back with it, "L INE L1"), so each LINE section is one
  // segment. Ties would need T as the marker, and GMT knows no `*` dummy: a
  // product of L lines without missing values.
  ASSERT_EQ(std::system("command -v gmt >/dev/null 2>&1"), 0) << "GMT is missing (deploy/install-deps.sh)";
  const fs::path d = temp_dir("gmt");
  auto rows = product_rows({"L1", "L2", "L3"}, 20);
  for (ProductRow& r : rows)
    if (!std::isfinite(r.dg_mgal.z())) r.dg_mgal.z() = 1.0;
  const std::string xyz = write_text(d / "g.xyz", product_xyz(rows, sample_metadata(), "f"));
  const std::string cmd = "gmt convert " + xyz + " --IO_HEADER_MARKER=/ --IO_SEGMENT_MARKER=L --FORMAT_FLOAT_OUT=%.10f";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::vector<std::vector<double>> got;
  int segments = 0;
  char buf[1024];
  while (std::fgets(buf, sizeof buf, pipe.get())) {
    if (buf[0] == 'L') {
      ++segments;
      continue;
    }
    std::istringstream in(buf);
    got.emplace_back(std::istream_iterator<double>(in), std::istream_iterator<double>());
  }
  EXPECT_EQ(pclose(pipe.release()), 0);
  EXPECT_EQ(segments, 3);
  std::vector<const ProductRow*> on_lines;
  for (const ProductRow& r : rows)
    if (!r.line.empty()) on_lines.push_back(&r);
  ASSERT_EQ(got.size(), on_lines.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].size(), 10u) << i;
    EXPECT_NEAR(got[i][1], on_lines[i]->lat_deg, 5e-10);
    EXPECT_NEAR(got[i][2], on_lines[i]->lon_deg, 5e-10);
    EXPECT_NEAR(got[i][6], on_lines[i]->dg_mgal.z(), 5e-5);
  }
}
