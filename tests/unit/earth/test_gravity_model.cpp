// The cached normal-gravity model equals GeographicLib's closed form.
#include <gtest/gtest.h>

#include "engine/earth/gravity_model.hpp"

using namespace strapgrav;

TEST(GravityModel, CachedNormalGravityMatchesClosedForm) {
  const NormalGravityModel m;
  double worst = 0.0;
  // A path that wanders through many expansion boxes and their corners.
  for (int k = 0; k < 200000; ++k) {
    const double lat = 0.3 + 2.7e-6 * k + 4e-5 * std::sin(0.01 * k);
    const double h = 3000.0 + 800.0 * std::sin(0.0003 * k) + 90.0 * std::cos(0.05 * k);
    const Eigen::Vector3d a = m.gravity_ned(lat, 0.0, h);
    const Eigen::Vector3d b = earth::normal_gravity_ned(lat, h);
    worst = std::max(worst, (a - b).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-11) << "max deviation " << worst << " m/s²";  // 1e-6 mGal
}
