// The "rtm" config of process and the reduction's coverage check.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "engine/core/error.hpp"
#include "engine/core/units.hpp"
#include "engine/formats/dem_file.hpp"
#include "engine/processing/processing_config.hpp"
#include "engine/processing/rtm_reduction.hpp"
#include "tests/unit/terrain/terrain_fixture.hpp"

namespace strapgrav {
namespace {

namespace fs = std::filesystem;

/// The rough terrain on 46..46.5 N, 10..10.5 E as dem.asc in a directory of its own.
struct DemFile {
  fs::path dir = fs::temp_directory_path() / ("strapgrav-rtm-red-" + std::to_string(::getpid()));
  DemFile() {
    fs::create_directories(dir);
    write_esri_ascii_grid(test::make_grid(46.0, 10.0, 15.0, 120, 120, test::rough_height_m), (dir / "dem.asc").string());
  }
  ~DemFile() { fs::remove_all(dir); }

  /// The reduction by this DEM, heights above the ellipsoid, 10-km radius, 10′ reference.
  [[nodiscard]] RtmConfig config() const {
    RtmConfig c;
    c.dem = (dir / "dem.asc").string();
    c.height_datum = "ellipsoid";
    c.settings = test::rtm_settings(10.0, 10.0);
    return c;
  }
};

TEST(RtmReduction, ConfigKeysRelativeToTheConfigFileAndStrict) {
  const DemFile f;
  const ProcessingConfig c = processing_config_from_json(
      nlohmann::json::parse(R"({"rtm":{"dem":"dem.asc","height_datum":"geoid","geoid_undulation_m":47,"radius_km":20}})"),
      f.dir.string());
  EXPECT_EQ(c.rtm.dem, (f.dir / "dem.asc").string());
  EXPECT_EQ(c.rtm.height_datum, "geoid");
  EXPECT_DOUBLE_EQ(c.rtm.geoid_undulation_m, 47.0);
  EXPECT_DOUBLE_EQ(c.rtm.settings.radius_km, 20.0);
  EXPECT_DOUBLE_EQ(c.rtm.settings.fine_arcsec, 15.0);
  EXPECT_DOUBLE_EQ(c.rtm.settings.reference_arcmin, 30.0);
  EXPECT_DOUBLE_EQ(c.rtm.settings.density_kg_m3, 2670.0);
  EXPECT_EQ(to_json(c)["rtm"]["height_datum"], "geoid");
  EXPECT_FALSE(to_json(default_processing_config()).contains("rtm"));  // absent: no reduction, as before

  auto field_of = [&](const std::string& text) {
    try {
      (void)processing_config_from_json(nlohmann::json::parse(text), f.dir.string());
    } catch (const InputError& e) {
      return e.field();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(field_of(R"({"rtm":{"dem":"dem.asc"}})"), "config.rtm.height_datum");
  EXPECT_EQ(field_of(R"({"rtm":{"dem":"nope.tif","height_datum":"geoid"}})"), "config.rtm.dem");
  EXPECT_EQ(field_of(R"({"rtm":{"dem":"dem.asc","height_datum":"ellipsoid","geoid_undulation_m":30}})"),
            "config.rtm.geoid_undulation_m");
  EXPECT_EQ(field_of(R"({"rtm":{"dem":"dem.asc","height_datum":"ellipsoid","radius":30}})"), "config.rtm.radius");
}

TEST(RtmReduction, RefusesADemNotCoveringTheTrackAndAppliesOneThatDoes) {
  const DemFile f;
  const RtmConfig c = f.config();
  auto fix = [](double lat, double lon) {
    GnssFix g;
    g.lat_rad = lat * kDeg_rad;
    g.lon_rad = lon * kDeg_rad;
    g.h_m = 4000.0;
    return g;
  };
  try {
    RtmReduction r(c, {fix(46.25, 10.25), fix(46.45, 10.25)});  // the radius reaches 4 km beyond the north edge
    FAIL() << "not refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dem.asc"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(north)"), std::string::npos) << e.what();
  }
  const RtmReduction r(c, {fix(46.2, 10.2), fix(46.3, 10.3)});
  EXPECT_GT(r.disturbance_ned(46.25 * kDeg_rad, 10.25 * kDeg_rad, 4000.0).norm() / kMgal_mps2, 1.0);
  EXPECT_EQ(r.report()["applied"], true);
  EXPECT_GT(r.report()["lattice_nodes"].get<int>(), 0);
}

TEST(RtmReduction, TheCacheFileCarriesTheNodesToTheNextFlight) {
  const DemFile f;
  RtmConfig c = f.config();
  c.cache = (f.dir / "dem.rtm-lattice").string();
  GnssFix a, b;
  a.lat_rad = 46.2 * kDeg_rad;
  a.lon_rad = 10.2 * kDeg_rad;
  b.lat_rad = 46.3 * kDeg_rad;
  b.lon_rad = 10.3 * kDeg_rad;
  Eigen::Vector3d first_value;
  {
    const RtmReduction r(c, {a, b});
    first_value = r.disturbance_ned(46.25 * kDeg_rad, 10.25 * kDeg_rad, 4000.0);
    EXPECT_EQ(r.report()["lattice_nodes_from_cache"], 0);
    r.save_cache();
  }
  ASSERT_TRUE(fs::exists(c.cache));
  const RtmReduction again(c, {a, b});
  EXPECT_GT(again.report()["lattice_nodes_from_cache"].get<int>(), 0);
  EXPECT_EQ(again.disturbance_ned(46.25 * kDeg_rad, 10.25 * kDeg_rad, 4000.0), first_value);
  EXPECT_EQ(again.report()["lattice_nodes"], again.report()["lattice_nodes_from_cache"]);  // nothing recomputed
  // Another density: the file is not of this model and is not used.
  RtmConfig other = c;
  other.settings.density_kg_m3 = 2000.0;
  const RtmReduction r2(other, {a, b});
  EXPECT_EQ(r2.report()["lattice_nodes_from_cache"], 0);
}

}  // namespace
}  // namespace strapgrav
