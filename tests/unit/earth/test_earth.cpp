// Earth model: radii, normal gravity, frame conversions against closed forms
// and GeographicLib.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/earth/earth.hpp"

using namespace strapgrav;

TEST(Earth, RadiiAtEquatorAndPole) {
  const auto r0 = earth::radii(0.0);
  EXPECT_NEAR(r0.prime_vertical_m, earth::kA_m, 1e-6);
  EXPECT_NEAR(r0.meridian_m, earth::kA_m * (1 - earth::kE2), 1e-6);
  const auto rp = earth::radii(M_PI / 2);
  EXPECT_NEAR(rp.prime_vertical_m, rp.meridian_m, 1e-6);  // equal at the pole
}

// The rates from sin φ and cos φ are those from the latitude (the radii and
// ω_ie exactly; ω_en,D to the rounding of tan φ), and ω_en is Groves eq. 5.44.
TEST(Earth, RatesFromSinCosMatchTheLatitudeForms) {
  const Eigen::Vector3d v(120.0, -45.0, 3.0);
  for (double lat_deg : {-70.0, -12.5, 0.0, 33.0, 61.0}) {
    const double lat = lat_deg * kDeg_rad;
    const double h = 2500.0;
    const earth::LatitudeSinCos sc(lat);
    const earth::Radii r = earth::radii(lat);
    EXPECT_EQ(earth::radii(sc).meridian_m, r.meridian_m);
    EXPECT_EQ(earth::radii(sc).prime_vertical_m, r.prime_vertical_m);
    EXPECT_EQ(earth::earth_rate_ned(sc), earth::earth_rate_ned(lat));
    const Eigen::Vector3d w_en = earth::transport_rate_ned(lat, h, v, r);
    EXPECT_NEAR(w_en.x(), v.y() / (r.prime_vertical_m + h), 1e-20);
    EXPECT_NEAR(w_en.y(), -v.x() / (r.meridian_m + h), 1e-20);
    EXPECT_NEAR(w_en.z(), -v.y() * std::tan(lat) / (r.prime_vertical_m + h), 1e-20);
    EXPECT_LT((earth::transport_rate_ned(sc, h, v, r) - w_en).norm(), 1e-15 * w_en.norm());
    EXPECT_LT((earth::transport_rate_ned_tan(sc.sin_lat / sc.cos_lat, h, v, r) - w_en).norm(),
              1e-15 * w_en.norm());
  }
}

TEST(Earth, NormalGravityMatchesSomigliana) {
  // Somigliana's closed form on the ellipsoid (WGS84, NIMA TR8350.2 eq. 4-1).
  const double ge = 9.7803253359, k = 0.00193185265241;
  for (double lat_deg : {0.0, 30.0, 50.0, 89.0}) {
    const double s = std::sin(lat_deg * M_PI / 180);
    const double somig = ge * (1 + k * s * s) / std::sqrt(1 - earth::kE2 * s * s);
    const auto g = earth::normal_gravity_ned(lat_deg * M_PI / 180, 0.0);
    EXPECT_NEAR(g.z(), somig, 1e-8) << lat_deg;
    EXPECT_NEAR(g.x(), 0.0, 1e-9) << "no north component on the ellipsoid";
  }
  // Free-air gradient ≈ −0.3086 mGal/m and a small north component at height.
  const auto g3 = earth::normal_gravity_ned(50 * M_PI / 180, 3000.0);
  const auto g0 = earth::normal_gravity_ned(50 * M_PI / 180, 0.0);
  EXPECT_NEAR((g3.z() - g0.z()) / 3000.0 / 1e-5, -0.3086, 0.002);
  EXPECT_GT(std::abs(g3.x()), 1e-6);
}

TEST(Earth, EcefRoundTripAndNedOffset) {
  const earth::Geodetic a{0.8, 0.3, 1234.5};
  const auto r = earth::geodetic_to_ecef(a.lat_rad, a.lon_rad, a.h_m);
  const auto b = earth::ecef_to_geodetic(r);
  EXPECT_NEAR(b.lat_rad, a.lat_rad, 1e-14);
  EXPECT_NEAR(b.lon_rad, a.lon_rad, 1e-14);
  EXPECT_NEAR(b.h_m, a.h_m, 1e-8);
  const Eigen::Vector3d d(1000.0, -500.0, 20.0);
  const auto c = earth::offset_by_ned(a, d);
  EXPECT_LT((earth::ned_offset(a, c) - d).norm(), 1e-8);
}

TEST(Earth, QuaternionHelpers) {
  const Eigen::Vector3d phi(0.1, -0.2, 0.3);
  const auto q = earth::rotation_vector_to_quaternion(phi);
  EXPECT_LT((earth::quaternion_to_rotation_vector(q) - phi).norm(), 1e-14);
  const Eigen::Vector3d small(1e-7, 2e-7, -3e-7);
  EXPECT_LT((earth::quaternion_to_rotation_vector(earth::rotation_vector_to_quaternion(small)) -
             small).norm(), 1e-20);
  const auto e = earth::quaternion_to_euler(earth::euler_to_quaternion(0.1, -0.2, 3.0));
  EXPECT_NEAR(e.x(), 0.1, 1e-14);
  EXPECT_NEAR(e.y(), -0.2, 1e-14);
  EXPECT_NEAR(e.z(), 3.0, 1e-14);
}
