// The crew's line plan (formats/line_plan.hpp): the three forms found by
// content, and bad plans refused naming the file, line or feature and field.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "engine/core/error.hpp"
#include "engine/formats/line_plan.hpp"
#include "tests/unit/test_support.hpp"

using namespace strapgrav;
namespace fs = std::filesystem;

namespace {

class LinePlanFile : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() / ("strapgrav-plan-" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
  /// Writes `text` to DIR/name and returns the path.
  std::string file(const std::string& name, const std::string& text) const {
    const fs::path p = dir / name;
    std::ofstream(p) << text;
    return p.string();
  }
  /// The message of reading a plan that must be refused.
  std::string refused(const std::string& name, const std::string& text) const {
    const std::string path = file(name, text);
    return test::error_of([&] { (void)read_line_plan(path); });
  }
};

}  // namespace

TEST_F(LinePlanFile, EndPointCsvInAnyColumnOrder) {
  // Named by content: a .txt with the end-point columns, reordered, with an extra column.
  const LinePlan p = read_line_plan(file("plan.txt",
                                         "lon1_deg,name,lat1_deg,lat2_deg,lon2_deg,comment\n"
                                         "10.0,L101,50.0,50.3,10.0,first\n"
                                         "10.1,L102,50.3,50.0,10.1,\n"));
  EXPECT_EQ(p.form, LinePlanForm::kEndPoints);
  ASSERT_EQ(p.lines.size(), 2u);
  EXPECT_EQ(p.lines[0].name, "L101");
  EXPECT_DOUBLE_EQ(p.lines[0].lat1_deg, 50.0);
  EXPECT_DOUBLE_EQ(p.lines[0].lon1_deg, 10.0);
  EXPECT_DOUBLE_EQ(p.lines[0].lat2_deg, 50.3);
  EXPECT_DOUBLE_EQ(p.lines[1].lon2_deg, 10.1);
  EXPECT_EQ(p.lines[1].vertices_deg.size(), 2u);
  EXPECT_NE(p.lines[1].where.find("plan.txt:3"), std::string::npos) << p.lines[1].where;
}

TEST_F(LinePlanFile, TimeWindowCsv) {
  const LinePlan p = read_line_plan(file("w.csv", "name,start_s,end_s\nL1,1000,1300.5\nT-2,2000,2100\n"));
  EXPECT_EQ(p.form, LinePlanForm::kTimeWindows);
  EXPECT_TRUE(p.has_time_windows());
  ASSERT_EQ(p.lines.size(), 2u);
  EXPECT_EQ(p.lines[1].name, "T-2");
  EXPECT_DOUBLE_EQ(p.lines[0].end_s, 1300.5);
}

TEST_F(LinePlanFile, GeoJsonLineStrings) {
  const LinePlan p = read_line_plan(file("plan.json", R"({"type": "FeatureCollection", "features": [
      {"type": "Feature", "properties": {"name": "1001", "note": "x"},
       "geometry": {"type": "LineString", "coordinates": [[10.0, 50.0, 3000], [10.0, 50.1], [10.0, 50.2]]}},
      {"type": "Feature", "properties": {"name": "T_1"},
       "geometry": {"type": "LineString", "coordinates": [[9.9, 50.1], [10.2, 50.1]]}}]})"));
  EXPECT_EQ(p.form, LinePlanForm::kGeoJson);
  ASSERT_EQ(p.lines.size(), 2u);
  EXPECT_EQ(p.lines[0].name, "1001");
  EXPECT_EQ(p.lines[0].vertices_deg.size(), 3u);
  EXPECT_DOUBLE_EQ(p.lines[0].lat1_deg, 50.0);  // [lon, lat]: the second is the latitude
  EXPECT_DOUBLE_EQ(p.lines[0].lat2_deg, 50.2);
  EXPECT_DOUBLE_EQ(p.lines[1].lon1_deg, 9.9);
}

TEST_F(LinePlanFile, WrittenPlanReadsBack) {
  PlannedLine a;
  a.name = "L101";
  a.lat1_deg = 50.123456789012345;
  a.lon1_deg = 10.1;
  a.lat2_deg = 50.4;
  a.lon2_deg = 10.1;
  const std::string path = (dir / "out.csv").string();
  write_line_plan_csv({a}, path);
  const LinePlan p = read_line_plan(path);
  ASSERT_EQ(p.lines.size(), 1u);
  EXPECT_EQ(p.lines[0].name, "L101");
  EXPECT_EQ(p.lines[0].lat1_deg, a.lat1_deg);  // full precision
}

TEST_F(LinePlanFile, BadCsvPlansAreRefusedNamingLineAndField) {
  std::string e = refused("a.csv", "line,x,y\nL1,1,2\n");
  EXPECT_NE(e.find("a.csv:1: not a line plan"), std::string::npos) << e;
  EXPECT_NE(e.find("name,start_s,end_s"), std::string::npos) << e;
  e = refused("b.csv", "name,lat1_deg,lon1_deg,lat2_deg,lon2_deg\nL1,50,10,50.1,10\nL1,50,10.1,50.1,10.1\n");
  EXPECT_NE(e.find("b.csv:3: name: 'L1' is planned twice"), std::string::npos) << e;
  e = refused("c.csv", "name,lat1_deg,lon1_deg,lat2_deg,lon2_deg\nL1,95,10,50.1,10\n");
  EXPECT_NE(e.find("c.csv:2: lat1_deg"), std::string::npos) << e;
  e = refused("d.csv", "name,lat1_deg,lon1_deg,lat2_deg,lon2_deg\nL 1,50,10,50.1,10\n");
  EXPECT_NE(e.find("d.csv:2: name: 'L 1'"), std::string::npos) << e;
  e = refused("e.csv", "name,lat1_deg,lon1_deg,lat2_deg,lon2_deg\n,50,10,50.1,10\n");
  EXPECT_NE(e.find("e.csv:2: name: empty"), std::string::npos) << e;
  e = refused("f.csv", "name,lat1_deg,lon1_deg,lat2_deg,lon2_deg\nL1,50,10,50,10\n");
  EXPECT_NE(e.find("f.csv:2: its ends are"), std::string::npos) << e;
  e = refused("g.csv", "name,lat1_deg,lon1_deg,lat2_deg,lon2_deg\nL1,50,ten,50.1,10\n");
  EXPECT_NE(e.find("g.csv:2"), std::string::npos) << e;
  EXPECT_NE(e.find("lon1_deg"), std::string::npos) << e;
  e = refused("h.csv", "name,lat1_deg,lon1_deg,lat2_deg\nL1,50,10,50.1\n");
  EXPECT_NE(e.find("lon2_deg"), std::string::npos) << e;
  e = refused("i.csv", "name,start_s,end_s\nL1,100,50\n");
  EXPECT_NE(e.find("i.csv:2: end_s"), std::string::npos) << e;
  e = refused("j.csv", "name,start_s,end_s\nL1,100,200\nL2,150,300\n");
  EXPECT_NE(e.find("j.csv:3: start_s: window of 'L2' overlaps that of 'L1'"), std::string::npos) << e;
  e = refused("k.csv", "name,start_s,end_s\n");
  EXPECT_NE(e.find("k.csv: the line plan has no lines"), std::string::npos) << e;
  e = refused("l.csv", "  \n");
  EXPECT_NE(e.find("l.csv: the line plan is empty"), std::string::npos) << e;
  e = test::error_of([&] { (void)read_line_plan((dir / "missing.csv").string()); });
  EXPECT_NE(e.find("missing.csv: cannot open"), std::string::npos) << e;
}

TEST_F(LinePlanFile, BadGeoJsonPlansAreRefusedNamingTheFeature) {
  auto feature = [](const std::string& props, const std::string& geometry) {
    return R"({"type": "FeatureCollection", "features": [{"type": "Feature", "properties": )" + props +
           R"(, "geometry": )" + geometry + "}]}";
  };
  const std::string line = R"({"type": "LineString", "coordinates": [[10, 50], [10, 50.1]]})";
  std::string e = refused("a.json", R"({"type": "Feature"})");
  EXPECT_NE(e.find("a.json: not a line plan"), std::string::npos) << e;
  e = refused("b.json", feature(R"({"name": "P1"})", R"({"type": "Polygon", "coordinates": []})"));
  EXPECT_NE(e.find("features[0].geometry.type: 'Polygon' is not a LineString"), std::string::npos) << e;
  e = refused("c.json", feature(R"({"title": "P1"})", line));
  EXPECT_NE(e.find("features[0].properties.name: missing"), std::string::npos) << e;
  e = refused("d.json", feature(R"({"name": "P1"})", R"({"type": "LineString", "coordinates": [[10, 50]]})"));
  EXPECT_NE(e.find("features[0].geometry.coordinates: a LineString needs two"), std::string::npos) << e;
  e = refused("e.json", feature(R"({"name": "P1"})", R"({"type": "LineString", "coordinates": [[50, 95], [10, 50]]})"));
  EXPECT_NE(e.find("features[0].geometry.coordinates[0]: latitude"), std::string::npos) << e;
  e = refused("f.json", R"({"type": "FeatureCollection", "features": [)");
  EXPECT_NE(e.find("f.json"), std::string::npos) << e;
}
