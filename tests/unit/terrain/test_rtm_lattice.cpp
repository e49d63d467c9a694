// The lattice cache against the direct sum, and its reuse.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "engine/terrain/rtm_lattice.hpp"
#include "tests/unit/terrain/terrain_fixture.hpp"

namespace strapgrav {
namespace {

TEST(RtmLattice, InterpolatesTheDirectSumAtSurveyHeight) {
  const RtmModel m(test::rough_dem(), test::rtm_settings(30.0, 15.0));
  RtmLatticeCache cache(m, default_lattice_spacing(m));
  double max_err = 0.0, max_effect = 0.0;
  for (int k = 0; k < 200; ++k) {  // a line across the peaks at ~4 km
    const double lat = 46.3 + 0.002 * k, lon = 10.3 + 0.0013 * k, h = 4000.0 + 37.0 * std::sin(0.1 * k);
    const Eigen::Vector3d d = m.effect_mgal(lat, lon, h), c = cache.effect_mgal(lat, lon, h);
    max_err = std::max(max_err, (d - c).norm());
    max_effect = std::max(max_effect, d.norm());
  }
  std::cout << "lattice interpolation: max error " << max_err << " mGal, max |effect| " << max_effect << " mGal\n";
  EXPECT_GT(max_effect, 5.0);
  EXPECT_LT(max_err, 0.01 * max_effect);
  // The same line again: nothing new to compute.
  const std::size_t nodes = cache.nodes();
  for (int k = 0; k < 200; ++k) (void)cache.effect_mgal(46.3 + 0.002 * k, 10.3 + 0.0013 * k, 4000.0 + 37.0 * std::sin(0.1 * k));
  EXPECT_EQ(cache.nodes(), nodes);
}

TEST(RtmLattice, ANodeIsTheDirectValue) {
  const RtmModel m(test::rough_dem(), test::rtm_settings(20.0));
  const RtmLatticeSpacing sp = default_lattice_spacing(m);
  RtmLatticeCache cache(m, sp);
  const double lat_node = std::round(46.5 / sp.dlat_deg) * sp.dlat_deg, lon_node = std::round(10.5 / sp.dlon_deg) * sp.dlon_deg;
  EXPECT_LT((cache.effect_mgal(lat_node, lon_node, 4000.0) - m.effect_mgal(lat_node, lon_node, 4000.0)).norm(), 1e-9);
}

TEST(RtmLattice, SerializedNodesServeAnotherCacheOfTheSameModelOnly) {
  const RtmSettings s = test::rtm_settings(15.0, 10.0);
  const RtmModel m(test::rough_dem(), s);
  RtmLatticeCache first(m, default_lattice_spacing(m));
  for (int k = 0; k < 50; ++k) (void)first.effect_mgal(46.4 + 0.002 * k, 10.4 + 0.002 * k, 4000.0);
  const std::string bytes = first.serialize();

  RtmLatticeCache second(m, default_lattice_spacing(m));
  ASSERT_TRUE(second.deserialize(bytes));
  EXPECT_EQ(second.nodes(), first.nodes());
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector3d a = first.effect_mgal(46.4 + 0.002 * k, 10.4 + 0.002 * k, 4000.0);
    EXPECT_EQ(second.effect_mgal(46.4 + 0.002 * k, 10.4 + 0.002 * k, 4000.0), a);
  }
  EXPECT_EQ(second.nodes(), first.nodes());  // nothing recomputed

  // Another density (another model) or a truncated file: not loaded.
  RtmSettings other = s;
  other.density_kg_m3 = 2200.0;
  const RtmModel m2(test::rough_dem(), other);
  RtmLatticeCache third(m2, default_lattice_spacing(m2));
  EXPECT_FALSE(third.deserialize(bytes));
  EXPECT_EQ(third.nodes(), 0u);
  RtmLatticeCache fourth(m, default_lattice_spacing(m));
  EXPECT_FALSE(fourth.deserialize(std::string_view(bytes).substr(0, bytes.size() - 5)));
  EXPECT_EQ(fourth.nodes(), 0u);
}

}  // namespace
}  // namespace strapgrav
