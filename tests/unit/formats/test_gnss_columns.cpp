// GNSS CSV exports with other column names and separators (issue 12,
// deliverable 2): the layout of gnss.columns / gnss.delimiter, read to the
// same fixes as gnss.csv, and the errors naming the config field and file.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "engine/core/error.hpp"
#include "engine/formats/gnss_columns.hpp"
#include "engine/formats/series_files.hpp"
#include "engine/formats/series_io.hpp"

using namespace strapgrav;
namespace fs = std::filesystem;

namespace {

/// A gnss.csv of three fixes, the second without velocity, none with a velocity σ.
const char* kStandard =
    "time_s,lat_deg,lon_deg,h_m,vn_mps,ve_mps,vd_mps,sn_m,se_m,sd_m,svn_mps,sve_mps,svd_mps\n"
    "1000.0,50.00000000001,10.00000000002,300.12345,1.5,-2.25,0.125,0.02,0.02,0.04,,,\n"
    "1001.0,50.00001000000,10.00002000000,301.00000,,,,0.02,0.02,0.04,,,\n"
    "1002.0,50.00002000000,10.00004000000,302.50000,1.25,-2.5,0.25,0.03,0.03,0.05,,,\n";

/// A GrafNav-like export of the same fixes: other names, another column
/// order, tab separated, an extra column.
const char* kExport =
    "GPSTime\tLatitude\tLongitude\tH-Ell\tSDNorth\tSDEast\tSDHeight\tVNorth\tVEast\tVDown\tQ\n"
    "1000.0\t50.00000000001\t10.00000000002\t300.12345\t0.02\t0.02\t0.04\t1.5\t-2.25\t0.125\t1\n"
    "1001.0\t50.00001000000\t10.00002000000\t301.00000\t0.02\t0.02\t0.04\t\t\t\t1\n"
    "1002.0\t50.00002000000\t10.00004000000\t302.50000\t0.03\t0.03\t0.05\t1.25\t-2.5\t0.25\t1\n";

GnssCsvLayout export_layout() {
  GnssCsvLayout l;
  l.columns = {{"time_s", "GPSTime"}, {"lat_deg", "Latitude"}, {"lon_deg", "Longitude"}, {"h_m", "H-Ell"},
               {"vn_mps", "VNorth"},  {"ve_mps", "VEast"},     {"vd_mps", "VDown"},      {"sn_m", "SDNorth"},
               {"se_m", "SDEast"},    {"sd_m", "SDHeight"}};
  l.delimiter = '\t';
  return l;
}

/// Fixes equal in every bit (NaN where both are NaN).
void expect_same(const std::vector<GnssFix>& a, const std::vector<GnssFix>& b) {
  ASSERT_EQ(a.size(), b.size());
  auto same = [](double x, double y) { return (std::isnan(x) && std::isnan(y)) || x == y; };
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].time_s, b[i].time_s);
    EXPECT_EQ(a[i].lat_rad, b[i].lat_rad);
    EXPECT_EQ(a[i].lon_rad, b[i].lon_rad);
    EXPECT_EQ(a[i].h_m, b[i].h_m);
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(same(a[i].vel_ned_mps[k], b[i].vel_ned_mps[k])) << i << " " << k;
      EXPECT_TRUE(same(a[i].sigma_pos_ned_m[k], b[i].sigma_pos_ned_m[k])) << i << " " << k;
      EXPECT_TRUE(same(a[i].sigma_vel_ned_mps[k], b[i].sigma_vel_ned_mps[k])) << i << " " << k;
    }
  }
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

/// A temporary file with `text`, removed with the object.
struct TempFile {
  std::string path;
  explicit TempFile(const std::string& name, const std::string& text)
      : path((fs::temp_directory_path() / ("strapgrav-gc-" + std::to_string(::getpid()) + "-" + name)).string()) {
    std::ofstream(path) << text;
  }
  ~TempFile() { fs::remove(path); }
};

}  // namespace

TEST(GnssColumns, AnExportReadsToTheFixesOfGnssCsv) {
  std::istringstream standard(kStandard), exported(kExport);
  const auto a = read_gnss_csv(standard, "gnss.csv");
  const auto b = read_gnss_csv(exported, "export.txt", export_layout());
  expect_same(a, b);
  // The same through detection by content, from a file.
  const TempFile f("export.txt", kExport);
  GnssFormat format = GnssFormat::kRtklibPos;
  expect_same(a, read_gnss_file(f.path, {}, &format, export_layout()));
  EXPECT_EQ(format, GnssFormat::kCsv);
  // Without the map the export is not recognised.
  EXPECT_NE(error_of([&] { (void)read_gnss_file(f.path); }).find("not a GNSS file"), std::string::npos);
}

TEST(GnssColumns, SemicolonAndBlankSeparatedExports) {
  std::istringstream standard(kStandard);
  const auto a = read_gnss_csv(standard, "gnss.csv");
  std::string semi = kStandard;
  for (char& c : semi)
    if (c == ',') c = ';';
  GnssCsvLayout l;
  l.delimiter = ';';
  std::istringstream s1(semi);
  expect_same(a, read_gnss_csv(s1, "semi.csv", l));
  // Aligned text (runs of blanks) needs every row complete: the fixes with velocities.
  const char* aligned =
      "  time_s    lat_deg          lon_deg         h_m\n"
      "  1000.0    50.00000000001   10.00000000002  300.12345\n"
      "  1002.0    50.00002000000   10.00004000000  302.50000\n";
  l.delimiter = ' ';
  std::istringstream s2(aligned);
  const auto b = read_gnss_csv(s2, "aligned.txt", l);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[1].time_s, a[2].time_s);
  EXPECT_EQ(b[1].lat_rad, a[2].lat_rad);
  EXPECT_EQ(b[1].h_m, a[2].h_m);
}

TEST(GnssColumns, AMissingMappedColumnNamesTheConfigFieldAndTheFile) {
  GnssCsvLayout l = export_layout();
  l.columns["h_m"] = "HEll";  // the file says H-Ell
  const TempFile f("export.txt", kExport);
  const std::string m = error_of([&] { (void)read_gnss_file(f.path, {}, nullptr, l); });
  EXPECT_NE(m.find(f.path), std::string::npos) << m;
  EXPECT_NE(m.find("'HEll'"), std::string::npos) << m;
  EXPECT_NE(m.find("config gnss.columns.h_m"), std::string::npos) << m;
  EXPECT_NE(m.find("found columns: GPSTime, Latitude"), std::string::npos) << m;
  // A bad value names the file's column.
  std::string bad = kExport;
  bad.replace(bad.find("300.12345"), 9, "abc");
  std::istringstream in(bad);
  const std::string v = error_of([&] { (void)read_gnss_csv(in, "export.txt", export_layout()); });
  EXPECT_NE(v.find("export.txt:2: column 'H-Ell': not a number"), std::string::npos) << v;
}

TEST(GnssColumns, ConfigKeysAreCheckedAndRoundTrip) {
  const nlohmann::json j = {{"columns", {{"time_s", "GPSTime"}, {"lat_deg", "Latitude"}}}, {"delimiter", "tab"}};
  JsonObject o(j, "config.gnss");
  const GnssCsvLayout l = gnss_csv_layout_from_json(o);
  o.finish();
  EXPECT_EQ(l.delimiter, '\t');
  EXPECT_EQ(l.file_column("lat_deg"), "Latitude");
  EXPECT_EQ(l.file_column("h_m"), "h_m");
  EXPECT_EQ(l.origin("time_s"), "config gnss.columns.time_s");
  EXPECT_EQ(l.origin("h_m"), "");
  nlohmann::json back = nlohmann::json::object();
  add_to_json(l, back);
  EXPECT_EQ(back, j);

  auto error = [](const nlohmann::json& g) {
    return error_of([&] {
      JsonObject x(g, "config.gnss");
      (void)gnss_csv_layout_from_json(x);
    });
  };
  const std::string unknown = error({{"columns", {{"latitude_deg", "Lat"}}}});
  EXPECT_NE(unknown.find("config.gnss.columns.latitude_deg: unknown GNSS column"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("did you mean \"lat_deg\""), std::string::npos) << unknown;
  EXPECT_NE(error({{"columns", {{"h_m", ""}}}}).find("config.gnss.columns.h_m"), std::string::npos);
  EXPECT_NE(error({{"columns", {{"h_m", 3}}}}).find("config.gnss.columns.h_m"), std::string::npos);
  EXPECT_NE(error({{"columns", "GPSTime"}}).find("config.gnss.columns: expected an object"), std::string::npos);
  EXPECT_NE(error({{"delimiter", "colon"}}).find("config.gnss.delimiter: must be one of"), std::string::npos);
}
