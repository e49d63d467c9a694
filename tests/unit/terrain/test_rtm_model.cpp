// The multi-resolution RTM sum against the sum of all fine prisms, its
// signs, flat terrain, the reference surface and the coverage check.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "engine/core/error.hpp"
#include "engine/terrain/rtm_model.hpp"
#include "tests/unit/terrain/terrain_fixture.hpp"

namespace strapgrav {
namespace {

RtmSettings small_radius() {
  RtmSettings s;
  s.radius_km = 30.0;  // keeps the all-prism reference fast
  s.reference_arcmin = 15.0;
  return s;
}

TEST(RtmModel, SchemeMatchesTheSumOfAllFinePrisms) {
  const RtmModel m(test::rough_dem(), small_radius());
  // Points at 4 km (the survey height), 500 m over a peak, and on a slope.
  struct P { double lat, lon, h; double tol_rel; };
  const P pts[] = {{46.5, 10.5, 4000.0, 2e-3}, {46.31, 10.62, 4200.0, 2e-3}, {46.42, 10.44, 1500.0, 5e-3}};
  for (const P& p : pts) {
    const Eigen::Vector3d fast = m.effect_mgal(p.lat, p.lon, p.h), ref = m.effect_all_prisms_mgal(p.lat, p.lon, p.h);
    const double err = (fast - ref).norm();
    std::cout << "scheme error at (" << p.lat << ", " << p.lon << ", " << p.h << " m): " << err << " mGal of |effect| "
              << ref.norm() << " mGal\n";
    EXPECT_GT(ref.norm(), 1.0);  // the terrain is rough: effects of mGal at least
    EXPECT_LT(err, p.tol_rel * ref.norm() + 0.02);
  }
}

TEST(RtmModel, FlatTerrainHasNoEffect) {
  const DemGrid flat = test::make_grid(46.0, 10.0, 15.0, 120, 120, [](double, double) { return 650.0; });
  const RtmModel m(flat, small_radius());
  EXPECT_LT(m.effect_mgal(46.25, 10.25, 3000.0).norm(), 1e-9);
}

TEST(RtmModel, ABumpAboveTheReferencePullsDownAndTowardsIt) {
  // One hill on a flat plain: above its summit δg_down > 0; north of it, the
  // hill is to the south, so δg_north < 0.
  auto hill = [](double lat, double lon) {
    const double dn = (lat - 46.25) * 111.2, de = (lon - 10.25) * 77.0;
    return 500.0 + 1500.0 * std::exp(-(dn * dn + de * de) / 4.0);
  };
  const RtmModel m(test::make_grid(46.0, 10.0, 15.0, 120, 120, hill), small_radius());
  const Eigen::Vector3d top = m.effect_mgal(46.25, 10.25, 4000.0), north = m.effect_mgal(46.30, 10.25, 4000.0);
  EXPECT_GT(top.z(), 1.0);
  EXPECT_NEAR(top.x(), 0.0, 0.05 * top.z());
  EXPECT_LT(north.x(), -0.5);
}

TEST(RtmModel, ReferenceSurfaceIsTheMovingAverage) {
  // A plane is its own moving average away from the edges; a DEM finer than
  // the fine resolution is block-averaged to it.
  const DemGrid plane = test::make_grid(46.0, 10.0, 5.0, 120, 120, [](double lat, double lon) { return 1000.0 * lat - 300.0 * lon; });
  const DemGrid avg = moving_average(plane, 5.0 / 60.0);
  EXPECT_NEAR(avg.at(60, 60), plane.at(60, 60), 1e-6);
  const DemGrid coarse = block_mean(plane, 15.0 / 3600.0);
  EXPECT_EQ(coarse.rows, 40);
  EXPECT_NEAR(coarse.dlat_deg, 15.0 / 3600.0, 1e-15);
  EXPECT_NEAR(coarse.at(10, 10), 1000.0 * coarse.lat_centre_deg(10) - 300.0 * coarse.lon_centre_deg(10), 1e-6);
}

TEST(RtmModel, ANonCoveringDemIsRefusedNamingTheUncoveredBox) {
  const RtmModel m(test::rough_dem(), RtmSettings{});
  const GeoBox need = m.needed_box({46.4, 46.6, 10.4, 10.6});  // 100 km around: beyond the 1° DEM
  try {
    require_covers(m.fine(), need);
    FAIL() << "not refused";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("synthetic.dem"), std::string::npos) << what;
    EXPECT_NE(what.find("uncovered"), std::string::npos) << what;
    EXPECT_NE(what.find("(south)"), std::string::npos) << what;
    EXPECT_NE(what.find("(east)"), std::string::npos) << what;
  }
  EXPECT_NO_THROW(require_covers(m.fine(), {46.2, 46.8, 10.2, 10.8}));
}

}  // namespace
}  // namespace strapgrav
