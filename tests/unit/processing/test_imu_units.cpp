// IMU records whose increments are not m/s and rad are refused naming what
// they look like (engine/processing/imu_units).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/core/units.hpp"
#include "engine/processing/imu_units.hpp"
#include "tests/unit/test_support.hpp"

using namespace strapgrav;
using strapgrav::test::error_of;

namespace {

/// 20 min at 200 Hz of a level flight with turbulence (roll and pitch
/// oscillating at 0.05-0.2 rad/s) and a rate-one turn, as increments.
std::vector<ImuSample> flight() {
  const double dt = 1.0 / 200.0;
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<ImuSample> s(240'000);
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double t = static_cast<double>(k) * dt;
    const double turn = (t > 600.0 && t < 720.0) ? 3.0 * kDeg_rad : 0.0;
    const Eigen::Vector3d w(0.1 * std::sin(2 * M_PI * t / 7.0), 0.05 * std::cos(2 * M_PI * t / 11.0), turn);
    s[k].time_s = 1000.0 + t;
    s[k].dv_mps = Eigen::Vector3d(0.3 * n(rng), 0.3 * n(rng), -kG0_mps2 + 1.0 * n(rng)) * dt;
    s[k].dtheta_rad = w * dt;
  }
  return s;
}

}  // namespace

TEST(ImuUnits, AFlightInMetresPerSecondAndRadiansPasses) {
  const auto s = flight();
  const ImuUnitsStatistics st = imu_units_statistics(s);
  EXPECT_NEAR(st.median_specific_force_mps2, kG0_mps2, 0.2);
  EXPECT_LT(st.p90_rotation_rate_radps, 0.2);
  EXPECT_EQ(error_of([&] { check_imu_units(s, "imu.csv"); }), "no error");
}

TEST(ImuUnits, AccelerationsGUnitsRatesAndDegreesAreNamed) {
  const double dt = 1.0 / 200.0;
  auto accelerations = flight();
  for (ImuSample& x : accelerations) x.dv_mps /= dt;
  const std::string a = error_of([&] { check_imu_units(accelerations, "imu.csv"); });
  EXPECT_NE(a.find("imu.csv: the velocity increments"), std::string::npos) << a;
  EXPECT_NE(a.find("look like accelerations"), std::string::npos) << a;
  auto g_units = flight();
  for (ImuSample& x : g_units) x.dv_mps /= kG0_mps2;
  EXPECT_NE(error_of([&] { check_imu_units(g_units, "imu.csv"); }).find("look like g units"), std::string::npos);
  auto rates = flight();
  for (ImuSample& x : rates) x.dtheta_rad /= dt;
  const std::string r = error_of([&] { check_imu_units(rates, "imu.csv"); });
  EXPECT_NE(r.find("the angle increments"), std::string::npos) << r;
  EXPECT_NE(r.find("rates (rad/s) given as increments would mean"), std::string::npos) << r;
  auto degrees = flight();
  for (ImuSample& x : degrees) x.dtheta_rad /= kDeg_rad;
  EXPECT_NE(error_of([&] { check_imu_units(degrees, "imu.csv"); }).find("degrees given as radians"), std::string::npos);
}
