// The simulator's synthetic terrain: peaks of the asked heights, its field
// the RTM effect of its DEM, in the simulation's truth; flat terrain adds
// nothing; the JSON is strict.
#include <gtest/gtest.h>

#include <algorithm>

#include "engine/core/error.hpp"
#include "engine/core/units.hpp"
#include "engine/simulation/simulator.hpp"
#include "engine/simulation/terrain_field.hpp"
#include "tests/unit/survey_scenario.hpp"

namespace strapgrav {
namespace {

/// One 10-km line at 4 km over a 30-km field, with or without the synthetic terrain.
Scenario terrain_flight(bool terrain, int peaks) {
  Scenario s = test::short_flight_scenario(1, 10, 4000, 30);
  s.gravity.terrain.enabled = terrain;
  s.gravity.terrain.peaks = peaks;
  s.gravity.terrain.radius_km = 15;
  s.gravity.terrain.reference_arcmin = 10;
  return make_ideal(s);
}

TEST(TerrainField, PeaksOfTheAskedHeights) {
  SyntheticTerrainSpec s;
  s.peaks = 12;
  const DemGrid dem = synthetic_terrain_dem(s, 50.0, 10.0, 30.0);
  const double top = *std::max_element(dem.height_m.begin(), dem.height_m.end());
  const double low = *std::min_element(dem.height_m.begin(), dem.height_m.end());
  EXPECT_GE(top - s.base_m, 0.95 * s.peak_min_m);  // a peak's summit lies within a cell of its centre
  EXPECT_LE(top - s.base_m, 2.0 * s.peak_max_m);   // overlaps at most add up
  EXPECT_GE(low, s.base_m);
  EXPECT_NEAR(dem.north_deg() - dem.south_deg, (30.0 + 2 * s.radius_km) / 111.2, 0.01);
}

TEST(TerrainField, TheSimulationTruthCarriesTheTerrainEffect) {
  const Simulation plain(terrain_flight(false, 0)), rough(terrain_flight(true, 30));
  ASSERT_EQ(plain.terrain(), nullptr);
  ASSERT_NE(rough.terrain(), nullptr);
  double max_diff_mgal = 0.0;
  for (double t = 0.0; t < rough.path().duration_s; t += 20.0) {
    const auto p = rough.trajectory().at_rel(t).nav;
    const Eigen::Vector3d d = rough.field().disturbance_ned(p.lat_rad, p.lon_rad, p.h_m) -
                              plain.field().disturbance_ned(p.lat_rad, p.lon_rad, p.h_m);
    const Eigen::Vector3d want = rough.terrain()->disturbance_ned(p.lat_rad, p.lon_rad, p.h_m);
    EXPECT_LT((d - want).norm(), 1e-12);
    max_diff_mgal = std::max(max_diff_mgal, d.norm() / kMgal_mps2);
  }
  EXPECT_GT(max_diff_mgal, 1.0);  // peaks of 2–3 km: an effect of mGal at 4 km
  // Flat terrain (no peaks): the field is the point masses' alone.
  const Simulation flat(terrain_flight(true, 0));
  const auto p = flat.trajectory().at_rel(300.0).nav;
  EXPECT_LT((flat.field().disturbance_ned(p.lat_rad, p.lon_rad, p.h_m) -
             plain.field().disturbance_ned(p.lat_rad, p.lon_rad, p.h_m)).norm(), 1e-15);
}

TEST(TerrainField, JsonIsStrictAndRoundTrips) {
  SyntheticTerrainSpec s;
  s.enabled = true;
  s.peaks = 7;
  s.seed = 42;
  const nlohmann::json j = to_json(s);  // JsonObject borrows the document
  JsonObject o(j, "scenario.gravity_field.terrain");
  const SyntheticTerrainSpec back = synthetic_terrain_spec_from_json(o);
  EXPECT_EQ(back.peaks, 7);
  EXPECT_EQ(back.seed, 42u);
  EXPECT_TRUE(back.enabled);
  const nlohmann::json jb{{"peaks", 3}, {"peak_hieght_m", 2000}};
  JsonObject bad(jb, "scenario.gravity_field.terrain");
  try {
    (void)synthetic_terrain_spec_from_json(bad);
    FAIL() << "unknown key accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("peak_hieght_m"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace strapgrav
