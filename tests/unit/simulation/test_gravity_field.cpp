// Synthetic point-mass gravity field: physics (sign, harmonicity, curl-free,
// gradient of the potential, upward smoothing), RMS calibration,
// determinism and strict JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "engine/earth/earth.hpp"
#include "engine/core/units.hpp"
#include "engine/simulation/gravity_field.hpp"

using namespace strapgrav;

namespace {


/// Geodetic point at north/east offsets (km) from the spec origin, height h_m.
earth::Geodetic point(const GravityFieldSpec& s, double north_km, double east_km, double h_m) {
  const earth::Geodetic o{s.origin_lat_deg * kDeg_rad, s.origin_lon_deg * kDeg_rad, 0.0};
  earth::Geodetic p = earth::offset_by_ned(o, Eigen::Vector3d(north_km * 1e3, east_km * 1e3, 0.0));
  p.h_m = h_m;  // back to the requested ellipsoidal height
  return p;
}

/// Test points: inside the survey square, at the ground and at flight levels.
std::vector<earth::Geodetic> test_points(const GravityFieldSpec& s) {
  std::vector<earth::Geodetic> pts;
  for (double h : {0.0, 300.0, 3000.0})
    for (const auto& ne : {std::pair{0.0, 0.0}, std::pair{-37.2, 51.9}, std::pair{71.3, -12.4},
                           std::pair{-88.0, -90.5}})
      pts.push_back(point(s, ne.first, ne.second, h));
  return pts;
}

/// Jacobian J(i,j) = ∂(∇T)_i/∂x_j in the local NED frame at p, by central
/// differences of the analytic ECEF gradient with step step_m.
Eigen::Matrix3d gradient_jacobian_ned(const PointMassField& f, const earth::Geodetic& p,
                                      double step_m) {
  const Eigen::Matrix3d cen = earth::ecef_to_ned(p.lat_rad, p.lon_rad);
  const Eigen::Vector3d r = earth::geodetic_to_ecef(p.lat_rad, p.lon_rad, p.h_m);
  Eigen::Matrix3d j;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d u = cen.row(k).transpose();  // NED axis k in ECEF
    const Eigen::Vector3d gp = cen * f.gradient_ecef(r + step_m * u);
    const Eigen::Vector3d gm = cen * f.gradient_ecef(r - step_m * u);
    j.col(k) = (gp - gm) / (2.0 * step_m);
  }
  return j;
}

double rms_down_random(const PointMassField& f, const GravityFieldSpec& s, double h_m, int n,
                       unsigned seed) {
  std::mt19937_64 eng(seed);
  std::uniform_real_distribution<double> u(-0.5 * s.extent_km, 0.5 * s.extent_km);
  double ss = 0.0;
  for (int i = 0; i < n; ++i) {
    const earth::Geodetic p = point(s, u(eng), u(eng), h_m);
    const double d = f.disturbance_ned(p.lat_rad, p.lon_rad, p.h_m).z();
    ss += d * d;
  }
  return std::sqrt(ss / n);
}

}  // namespace

TEST(GravityField, SinglePointMassSignAndMagnitude) {
  // A positive mass 2 km below the point (on the same ellipsoid normal):
  // δg_down = GM/d² > 0, no horizontal component, T = GM/d.
  const double lat = 47.0 * kDeg_rad;
  const double lon = 8.0 * kDeg_rad;
  const double gm = 1.0e4;  // m³/s² (≈ 1.5e14 kg)
  const double d = 2000.0;
  const PointMassField f({PointMass{earth::geodetic_to_ecef(lat, lon, -d), gm}});
  ASSERT_EQ(f.size(), 1u);
  const Eigen::Vector3d g = f.disturbance_ned(lat, lon, 0.0);
  EXPECT_NEAR(g.z(), gm / (d * d), 1e-12 * gm / (d * d));
  EXPECT_NEAR(g.x(), 0.0, 1e-9 * g.z());
  EXPECT_NEAR(g.y(), 0.0, 1e-9 * g.z());
  EXPECT_NEAR(f.potential(lat, lon, 0.0), gm / d, 1e-12 * gm / d);
  // North of the mass the field pulls back south (towards the mass).
  const earth::Geodetic n = earth::offset_by_ned({lat, lon, 0.0}, Eigen::Vector3d(500.0, 0.0, 0.0));
  EXPECT_LT(f.disturbance_ned(n.lat_rad, n.lon_rad, n.h_m).x(), 0.0);
  // A mass deficit gives the opposite sign.
  const PointMassField neg({PointMass{earth::geodetic_to_ecef(lat, lon, -d), -gm}});
  EXPECT_NEAR(neg.disturbance_ned(lat, lon, 0.0).z(), -gm / (d * d), 1e-12 * gm / (d * d));
}

TEST(GravityField, HarmonicAndCurlFree) {
  // Gradient tensor Γ = ∂(∇T)/∂x in a local Cartesian (NED) frame by central
  // differences (step 2 m) of the analytic gradient: for a harmonic T the trace
  // ∇²T vanishes and Γ is symmetric (∇×∇T = 0). The differencing error is
  // ~(step/d)² ≈ 3e-6 relative for the nearest source distance d ≳ 1.2 km
  // (at the ground); round-off ε·|∇T|/step ≈ 1e-19 s⁻² against |Γ| ≳ 1e-9 s⁻²
  // (1 E). Tolerance 1e-4 of the tensor's size (Σ|Γ_kk|, Frobenius norm).
  const GravityFieldSpec s;
  const PointMassField f(s);
  for (const auto& p : test_points(s)) {
    const Eigen::Matrix3d j = gradient_jacobian_ned(f, p, 2.0);
    const double diag_abs = j.diagonal().cwiseAbs().sum();
    ASSERT_GT(diag_abs, 1e-9) << "tensor too small to test at h=" << p.h_m;
    EXPECT_LT(std::abs(j.trace()), 1e-4 * diag_abs) << "Laplacian at h=" << p.h_m;
    EXPECT_LT((j - j.transpose()).norm(), 1e-4 * j.norm()) << "curl at h=" << p.h_m;
  }
}

TEST(GravityField, LaplacianOfPotentialVanishes) {
  // ∇²T by the 7-point stencil on potential() itself (step 10 m): truncation
  // ~(step/d)²/12·|Γ| ≈ 6e-6·|Γ|; round-off ~ε·|T|/step² ≈ 1e-16·10/100
  // = 1e-17 s⁻² and the ~1e-9 m rounding of ECEF coordinates gives
  // |∇T|·1e-9/step² ≈ 3e-15 s⁻², both ≪ 1e-4·|Γ| (|Γ| ≳ 1e-9 s⁻²).
  const GravityFieldSpec s;
  const PointMassField f(s);
  const double h = 10.0;
  for (const auto& p : test_points(s)) {
    const Eigen::Matrix3d cen = earth::ecef_to_ned(p.lat_rad, p.lon_rad);
    const Eigen::Vector3d r = earth::geodetic_to_ecef(p.lat_rad, p.lon_rad, p.h_m);
    const double t0 = f.potential_ecef(r);
    double lap = 0.0;
    double diag_abs = 0.0;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d u = cen.row(k).transpose();
      const double tkk =
          (f.potential_ecef(r + h * u) - 2.0 * t0 + f.potential_ecef(r - h * u)) / (h * h);
      lap += tkk;
      diag_abs += std::abs(tkk);
    }
    ASSERT_GT(diag_abs, 1e-9);
    EXPECT_LT(std::abs(lap), 1e-4 * diag_abs) << "h=" << p.h_m;
  }
}

TEST(GravityField, DisturbanceIsGradientOfPotential) {
  // Central differences of potential() along the NED axes (points placed
  // exactly with earth::offset_by_ned, step 1 m) against disturbance_ned().
  // Truncation: step²/6·|∂³T| ≈ (1 m / 1.2 km)²·|δg| < 1e-6·|δg| ≈ 1e-4 mGal
  // at worst (at the ground next to a shallow source), ~1e-7·|δg| at 3000 m;
  // round-off ε·|T|/step ≈ 1e-15 m/s² and the ~1e-9 m geodetic round trip
  // ≈ |δg|·1e-9 m/step, both ≪ 1e-4 mGal. Tolerance: 1e-4 mGal + 1e-6·|δg|.
  const GravityFieldSpec s;
  const PointMassField f(s);
  const double step = 1.0;
  for (const auto& p : test_points(s)) {
    const Eigen::Vector3d g = f.disturbance_ned(p.lat_rad, p.lon_rad, p.h_m);
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[k] = step;
      const earth::Geodetic a = earth::offset_by_ned(p, d);
      const earth::Geodetic b = earth::offset_by_ned(p, -d);
      const double fd = (f.potential(a.lat_rad, a.lon_rad, a.h_m) -
                         f.potential(b.lat_rad, b.lon_rad, b.h_m)) / (2.0 * step);
      EXPECT_NEAR(fd / kMgal_mps2, g[k] / kMgal_mps2, 1e-4 + 1e-6 * g.norm() / kMgal_mps2)
          << "axis " << k << " h=" << p.h_m;
    }
  }
}

TEST(GravityField, RmsAtReferenceHeightMatchesSpec) {
  // The scaling grid and these random test points are independent samples of
  // the same field; agreement within 5 % shows the grid resolves the field.
  for (const auto& [rms, seed, href] :
       {std::tuple{30.0, 1u, 3000.0}, std::tuple{20.0, 7u, 3000.0}, std::tuple{50.0, 42u, 2000.0}}) {
    GravityFieldSpec s;
    s.rms_mgal = rms;
    s.seed = seed;
    s.reference_height_m = href;
    const PointMassField f(s);
    EXPECT_EQ(f.size(), 1000u);
    const double got = rms_down_random(f, s, href, 4000, 99) / kMgal_mps2;
    EXPECT_NEAR(got / rms, 1.0, 0.05) << "rms " << rms << " seed " << seed << ": " << got;
    std::cout << "[ measured ] rms target " << rms << " mGal at " << href << " m, seed " << seed
              << ": " << got << " mGal on independent points\n";
  }
}

TEST(GravityField, AttenuatesAndSmoothsWithHeight) {
  // Upward continuation: the RMS falls with height, and the short
  // wavelengths fall fastest. Roughness R = RMS of the second along-track
  // difference (100 m spacing) / RMS of the de-meaned signal over 100 km
  // profiles; R(3000 m) must be well below R(0 m).
  const GravityFieldSpec s;
  const PointMassField f(s);
  double prev = std::numeric_limits<double>::infinity();
  for (double h : {0.0, 1000.0, 3000.0, 6000.0}) {
    const double r = rms_down_random(f, s, h, 2000, 5);
    EXPECT_LT(r, prev) << h;
    std::cout << "[ measured ] RMS dgd at " << h << " m: " << r / kMgal_mps2 << " mGal\n";
    prev = r;
  }
  auto roughness = [&](double h_m) {
    double ss_d2 = 0.0;
    double ss = 0.0;
    std::size_t n_d2 = 0;
    std::size_t n = 0;
    for (const double east_km : {-60.0, -20.0, 10.0, 45.0, 80.0}) {
      std::vector<double> v;
      for (int i = 0; i <= 1000; ++i) {
        const earth::Geodetic p = point(s, -50.0 + 0.1 * i, east_km, h_m);
        v.push_back(f.disturbance_ned(p.lat_rad, p.lon_rad, p.h_m).z());
      }
      double mean = 0.0;
      for (double x : v) mean += x;
      mean /= static_cast<double>(v.size());
      for (double x : v) ss += (x - mean) * (x - mean);
      n += v.size();
      for (std::size_t i = 1; i + 1 < v.size(); ++i) {
        const double d2 = v[i + 1] - 2.0 * v[i] + v[i - 1];
        ss_d2 += d2 * d2;
      }
      n_d2 += v.size() - 2;
    }
    return std::sqrt(ss_d2 / static_cast<double>(n_d2)) / std::sqrt(ss / static_cast<double>(n));
  };
  const double r0 = roughness(0.0);
  const double r3000 = roughness(3000.0);
  EXPECT_LT(r3000, 0.3 * r0) << "R(0)=" << r0 << " R(3000)=" << r3000;
  std::cout << "[ measured ] roughness R(0 m) = " << r0 << ", R(3000 m) = " << r3000 << "\n";
}

TEST(GravityField, DeterministicFromSeed) {
  GravityFieldSpec s;
  const PointMassField a(s);
  const PointMassField b(s);
  s.seed = 2;
  const PointMassField c(s);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.source(i).r_ecef_m, b.source(i).r_ecef_m);
    EXPECT_EQ(a.source(i).gm_m3ps2, b.source(i).gm_m3ps2);
  }
  const earth::Geodetic p = point(s, 12.0, -7.0, 3000.0);
  const Eigen::Vector3d ga = a.disturbance_ned(p.lat_rad, p.lon_rad, p.h_m);
  EXPECT_EQ(ga, b.disturbance_ned(p.lat_rad, p.lon_rad, p.h_m));
  EXPECT_GT((ga - c.disturbance_ned(p.lat_rad, p.lon_rad, p.h_m)).norm(), 0.1 * kMgal_mps2);
}

TEST(GravityField, DisabledIsZero) {
  GravityFieldSpec s;
  s.enabled = false;
  const PointMassField f(s);
  EXPECT_EQ(f.size(), 0u);
  EXPECT_EQ(f.disturbance_ned(0.8, 0.2, 3000.0), Eigen::Vector3d::Zero());
  EXPECT_EQ(f.potential(0.8, 0.2, 3000.0), 0.0);
  s.enabled = true;
  s.rms_mgal = 0.0;
  EXPECT_EQ(PointMassField(s).size(), 0u);
}

TEST(GravityField, JsonOverridesRoundTripAndStrictness) {
  const nlohmann::json j = nlohmann::json::parse(R"({
      "origin_lat_deg": -33.5, "origin_lon_deg": -70.6, "extent_km": 150, "rms_mgal": 25,
      "reference_height_m": 4000, "seed": 17,
      "layers": [{"depth_m": 2000, "count": 50, "weight": 1},
                 {"depth_m": 20000, "count": 20, "weight": 2}]})");
  JsonObject o(j, "scenario.gravity");
  const GravityFieldSpec s = gravity_field_spec_from_json(o);
  EXPECT_DOUBLE_EQ(s.origin_lat_deg, -33.5);
  EXPECT_DOUBLE_EQ(s.extent_km, 150.0);
  EXPECT_EQ(s.seed, 17u);
  ASSERT_EQ(s.layers.size(), 2u);
  EXPECT_EQ(s.layers[1].count, 20);
  EXPECT_EQ(PointMassField(s).size(), 70u);

  const nlohmann::json echo = to_json(s);
  JsonObject o2(echo, "echo");
  EXPECT_EQ(to_json(gravity_field_spec_from_json(o2)), echo);
  // Defaults round-trip too.
  const nlohmann::json def = to_json(GravityFieldSpec{});
  JsonObject o3(def, "def");
  EXPECT_EQ(to_json(gravity_field_spec_from_json(o3)), def);

  auto error_of = [](const std::string& text) -> std::string {
    const nlohmann::json jj = nlohmann::json::parse(text);
    JsonObject oo(jj, "scenario.gravity");
    try {
      (void)gravity_field_spec_from_json(oo);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(error_of(R"({"rms_mgl": 30})").find("scenario.gravity.rms_mgl"), std::string::npos);
  EXPECT_NE(error_of(R"({"layers": [{"depth_m": 1000, "count": 5, "weight": 1, "x": 0}]})")
                .find("scenario.gravity.layers[0].x"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"layers": [{"depth_m": 1000, "weight": 1}]})")
                .find("scenario.gravity.layers[0].count"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"rms_mgal": -1})").find("scenario.gravity.rms_mgal"), std::string::npos);
  EXPECT_NE(error_of(R"({"layers": [{"depth_m": 1000, "count": 0, "weight": 1}]})")
                .find("scenario.gravity.layers"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"seed": 1.5})").find("scenario.gravity.seed"), std::string::npos);
}
