// The prism's closed form against an independent evaluation: adaptive
// Gauss–Legendre integration of Gρ r′/|r′|³ over the volume (nodes computed
// here by Newton's method on the Legendre polynomial, nothing shared with the
// engine), the singular placements by splitting, the far field against a
// point mass.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "engine/terrain/prism.hpp"

namespace strapgrav {
namespace {

/// n-point Gauss–Legendre nodes and weights on [−1, 1] (Newton on P_n).
struct GaussLegendre {
  std::vector<double> x, w;
  explicit GaussLegendre(int n) {
    for (int i = 0; i < n; ++i) {
      double t = std::cos(M_PI * (i + 0.75) / (n + 0.5));
      double dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = t;
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (t * p1 - p0) / (t * t - 1.0);
        const double dt = p1 / dp;
        t -= dt;
        if (std::abs(dt) < 1e-16) break;
      }
      x.push_back(t);
      w.push_back(2.0 / ((1.0 - t * t) * dp * dp));
    }
  }
};

const GaussLegendre& gl() {
  static const GaussLegendre g(10);
  return g;
}

double gl_panel(const std::function<double(double)>& f, double a, double b) {
  const double h = 0.5 * (b - a), m = 0.5 * (a + b);
  double s = 0.0;
  for (std::size_t i = 0; i < gl().x.size(); ++i) s += gl().w[i] * f(m + h * gl().x[i]);
  return s * h;
}

/// Adaptive 1-D Gauss–Legendre: bisect until the halves agree with the whole
/// to tol (per panel; the levels of the nested integral get tolerances far
/// apart so that the inner ones' noise does not keep the outer bisecting).
double adaptive(const std::function<double(double)>& f, double a, double b, double whole, double tol, int depth) {
  const double m = 0.5 * (a + b);
  const double left = gl_panel(f, a, m), right = gl_panel(f, m, b);
  if (depth > 14 || std::abs(left + right - whole) <= tol) return left + right;
  return adaptive(f, a, m, left, tol, depth + 1) + adaptive(f, m, b, right, tol, depth + 1);
}

/// ∫_a^b f to a tolerance rel_tol of the first estimate of ∫|f| (not of
/// ∫f, which may vanish by symmetry), and at least 1e-14 absolute: an
/// integrand that is zero by symmetry (the east component over a prism
/// centred east–west) is rounding noise, which no bisection makes agree.
double integrate(const std::function<double(double)>& f, double a, double b, double rel_tol) {
  const double scale = gl_panel([&](double t) { return std::abs(f(t)); }, a, b);
  return adaptive(f, a, b, gl_panel(f, a, b), rel_tol * scale + 1e-14, 0);
}

/// Gρ ∫ r′_axis/|r′|³ dV by nested adaptive quadrature, m/s².
double numeric_component(const PrismBounds& p, double rho, int axis) {
  auto fz = [&](double x, double y) {
    return integrate(
        [&](double z) {
          const double r2 = x * x + y * y + z * z;
          const double c = axis == 0 ? x : axis == 1 ? y : z;
          return c / (r2 * std::sqrt(r2));
        },
        p.z1_m, p.z2_m, 1e-12);
  };
  auto fy = [&](double x) { return integrate([&](double y) { return fz(x, y); }, p.y1_m, p.y2_m, 1e-10); };
  return kNewtonG_m3pkgps2 * rho * integrate(fy, p.x1_m, p.x2_m, 1e-8);
}

Eigen::Vector3d numeric(const PrismBounds& p, double rho) {
  return {numeric_component(p, rho, 0), numeric_component(p, rho, 1), numeric_component(p, rho, 2)};
}

void expect_rel(const Eigen::Vector3d& got, const Eigen::Vector3d& want, double rel) {
  const double scale = want.norm();
  ASSERT_GT(scale, 0.0);
  for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(got[i] - want[i]), rel * scale) << "component " << i << " got " << got[i] << " want " << want[i];
}

TEST(Prism, MatchesNumericalIntegrationBelowAndBesideThePoint) {
  const double rho = 2670.0;
  // Below and offset (typical terrain cell under an aircraft), beside, above
  // (a negative RTM cell over a valley point), and close to an edge.
  const std::vector<PrismBounds> cases{
      {-200.0, 260.0, 100.0, 400.0, 800.0, 1500.0},
      {500.0, 900.0, -300.0, 200.0, -100.0, 300.0},
      {-150.0, 150.0, -150.0, 150.0, -900.0, -400.0},
      {60.0, 520.0, 40.0, 340.0, 80.0, 1080.0},
      {10.0, 470.0, 5.0, 305.0, 20.0, 1020.0},
  };
  for (const auto& p : cases) {
    const Eigen::Vector3d closed = prism_attraction_mps2(p, rho);
    expect_rel(closed, numeric(p, rho), 1e-6);
  }
}

TEST(Prism, SignsFollowTheMass) {
  // Mass below: g_down > 0; mass to the north and east: g_n, g_e > 0.
  const Eigen::Vector3d g = prism_attraction_mps2({100.0, 300.0, 50.0, 250.0, 100.0, 400.0}, 2670.0);
  EXPECT_GT(g.x(), 0.0);
  EXPECT_GT(g.y(), 0.0);
  EXPECT_GT(g.z(), 0.0);
  const Eigen::Vector3d neg = prism_attraction_mps2({100.0, 300.0, 50.0, 250.0, 100.0, 400.0}, -2670.0);
  EXPECT_NEAR((g + neg).norm(), 0.0, 1e-18);
}

TEST(Prism, SmallTerrainMatchesNumericalIntegration) {
  // A 3×3 block of columns of different heights (a tiny DEM), one point at
  // 300 m above its highest column: the sum of closed forms against the sum
  // of the numerical integrals of the columns.
  const double rho = 2670.0, cell = 400.0, point_down = -1200.0;  // the point at 1200 m, z down
  const double heights[3][3] = {{300.0, 550.0, 420.0}, {700.0, 900.0, 610.0}, {150.0, 480.0, 260.0}};
  Eigen::Vector3d closed = Eigen::Vector3d::Zero(), num = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const PrismBounds p{(i - 1.5) * cell + 130.0, (i - 0.5) * cell + 130.0, (j - 1.5) * cell - 70.0,
                          (j - 0.5) * cell - 70.0, -heights[i][j] - point_down, -point_down};
      closed += prism_attraction_mps2(p, rho);
      num += numeric(p, rho);
    }
  expect_rel(closed, num, 1e-6);
}

/// The prism split at the point's coordinates: the point on a corner of each part.
Eigen::Vector3d split_sum(const PrismBounds& p, double rho) {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  const double xs[3] = {p.x1_m, 0.0, p.x2_m}, ys[3] = {p.y1_m, 0.0, p.y2_m}, zs[3] = {p.z1_m, 0.0, p.z2_m};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) {
        const PrismBounds q{xs[i], xs[i + 1], ys[j], ys[j + 1], zs[k], zs[k + 1]};
        if (q.x1_m < q.x2_m && q.y1_m < q.y2_m && q.z1_m < q.z2_m) s += prism_attraction_mps2(q, rho);
      }
  return s;
}

TEST(Prism, SingularPlacementsAreFiniteAndConsistent) {
  const double rho = 2670.0;
  // The point inside, on a face and on an edge: every term finite, and the
  // whole equal to the sum over its parts split at the point.
  const std::vector<PrismBounds> cases{
      {-100.0, 300.0, -200.0, 150.0, -50.0, 400.0},   // inside
      {-100.0, 300.0, -200.0, 150.0, 0.0, 400.0},     // on the top face
      {0.0, 300.0, 0.0, 150.0, -50.0, 400.0},         // on a vertical edge
      {0.0, 300.0, -200.0, 150.0, 0.0, 400.0},        // on a horizontal edge
  };
  for (const auto& p : cases) {
    const Eigen::Vector3d g = prism_attraction_mps2(p, rho);
    ASSERT_TRUE(g.allFinite());
    expect_rel(g, split_sum(p, rho), 1e-10);
  }
  // On the top face of a laterally symmetric prism, g_n = g_e = 0 and
  // g_down is continuous through the face (the value 1 mm above it).
  const Eigen::Vector3d face = prism_attraction_mps2({-200.0, 200.0, -200.0, 200.0, 0.0, 300.0}, rho);
  EXPECT_NEAR(face.x(), 0.0, 1e-12 * face.z());
  EXPECT_NEAR(face.y(), 0.0, 1e-12 * face.z());
  const Eigen::Vector3d above = prism_attraction_mps2({-200.0, 200.0, -200.0, 200.0, 1e-3, 300.001}, rho);
  EXPECT_NEAR(face.z(), above.z(), 1e-5 * face.z());
}

TEST(Prism, FarFieldTendsToThePointMass) {
  const double rho = 2670.0, a = 460.0, b = 300.0, c = 500.0;
  const double mass = rho * a * b * c;
  double previous_error = 1.0;
  for (double d : {5e3, 2e4, 8e4}) {
    const Eigen::Vector3d centre(0.6 * d, 0.7 * d, 0.1 * d);
    const PrismBounds p{centre.x() - a / 2, centre.x() + a / 2, centre.y() - b / 2, centre.y() + b / 2,
                        centre.z() - c / 2, centre.z() + c / 2};
    const Eigen::Vector3d g = prism_attraction_mps2(p, rho), pm = point_mass_attraction_mps2(centre, mass);
    const double rel = (g - pm).norm() / pm.norm();
    // The quadrupole term: relative error ~ (size/d)².
    EXPECT_LT(rel, 2.0 * (a * a + b * b + c * c) / centre.squaredNorm());
    EXPECT_LT(rel, previous_error);
    previous_error = rel;
  }
}

TEST(Prism, DipoleTermCorrectsAnOffsetMass) {
  // A point mass at c + δ seen from far: the dipole form about c is closer
  // than the plain point mass at c, with the error of order (|δ|/|c|)².
  const Eigen::Vector3d c(3000.0, -2000.0, 2500.0), delta(150.0, 80.0, -200.0);
  const double m = 1e9;
  const Eigen::Vector3d exact = point_mass_attraction_mps2(c + delta, m);
  const double plain = (point_mass_attraction_mps2(c, m) - exact).norm();
  const double dipole = (point_mass_attraction_mps2(c, m, m * delta) - exact).norm();
  EXPECT_LT(dipole, 0.1 * plain);
}

}  // namespace
}  // namespace strapgrav
