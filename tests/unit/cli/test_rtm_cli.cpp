// `strapgrav rtm`: the effect at points equals the engine's, in the columns
// documented; a DEM not covering the points is refused naming the file and
// the uncovered box, and nothing is written.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "engine/formats/csv.hpp"
#include "engine/formats/dem_file.hpp"
#include "engine/terrain/rtm_model.hpp"
#include "tests/unit/cli_runner.hpp"
#include "tests/unit/terrain/terrain_fixture.hpp"

namespace strapgrav {
namespace {

namespace fs = std::filesystem;

TEST(RtmCli, WritesTheEngineEffectAtThePoints) {
  const fs::path dir = fs::temp_directory_path() / ("strapgrav-rtm-cli-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const DemGrid dem = test::make_grid(46.2, 10.2, 15.0, 144, 144, test::rough_height_m);
  write_esri_ascii_grid(dem, (dir / "dem.asc").string());
  std::ofstream((dir / "points.csv").string()) << "lat_deg,lon_deg,h_m\n46.5,10.5,4000\n46.45,10.55,3500.5\n46.52,10.47,4100\n";
  int status = 0;
  const std::string args = "rtm --dem " + (dir / "dem.asc").string() + " --points " + (dir / "points.csv").string() +
                           " --radius-km 15 --reference-arcmin 10 --out " + (dir / "rtm.csv").string();
  const std::string out = test::run_cli(args, &status);
  ASSERT_EQ(status, 0) << out;

  RtmSettings s;
  s.radius_km = 15.0;
  s.reference_arcmin = 10.0;
  const RtmModel model(read_dem_file((dir / "dem.asc").string()), s);
  CsvReader r((dir / "rtm.csv").string(), {"lat_deg", "lon_deg", "h_m", "dgn_rtm_mgal", "dge_rtm_mgal", "dgd_rtm_mgal"});
  int rows = 0;
  while (r.next()) {
    const Eigen::Vector3d want = model.effect_mgal(r.value(0), r.value(1), r.value(2));
    EXPECT_GT(want.norm(), 1.0);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(r.value(3 + k), want[k], 1e-4);
    ++rows;
  }
  EXPECT_EQ(rows, 3);

  // A point 50 km east of the DEM: refused, the DEM and the box named, no output.
  std::ofstream((dir / "far.csv").string()) << "lat_deg,lon_deg,h_m\n46.5,11.5,4000\n";
  const std::string refused = test::run_cli("rtm --dem " + (dir / "dem.asc").string() + " --points " +
                                                (dir / "far.csv").string() + " --radius-km 15 --out " + (dir / "far_out.csv").string(),
                                            &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(refused.find("dem.asc"), std::string::npos) << refused;
  EXPECT_NE(refused.find("uncovered"), std::string::npos) << refused;
  EXPECT_FALSE(fs::exists(dir / "far_out.csv"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace strapgrav
