// Closed-form prism attraction (Nagy, Papp & Benedek 2000) and the point
// mass with dipole used for cells far from the point.
#include "engine/terrain/prism.hpp"

#include <array>
#include <cmath>

namespace strapgrav {

namespace {

/// ln(a + r) with r = √(a² + b² + c²), free of the cancellation of a + r for
/// a < 0; 0 where a + r = 0 (b = c = 0, a ≤ 0), where every term that uses
/// it is multiplied by a zero coordinate (Nagy et al. 2000, §3).
double log_a_plus_r(double a, double bc2, double r) {
  if (a >= 0.0) return r > 0.0 ? std::log(a + r) : 0.0;
  if (bc2 <= 0.0) return 0.0;
  return std::log(bc2 / (r - a));
}

/// c·arctan(ab/(c r)), with the limit 0 at c = 0 (and at r = 0).
double c_atan(double a, double b, double c, double r) {
  if (c == 0.0 || r == 0.0) return 0.0;
  return c * std::atan(a * b / (c * r));
}

}  // namespace

Eigen::Vector3d prism_attraction_mps2(const PrismBounds& p, double density_kg_m3) {
  const std::array<double, 2> xs{p.x1_m, p.x2_m}, ys{p.y1_m, p.y2_m}, zs{p.z1_m, p.z2_m};
  double sx = 0.0, sy = 0.0, sz = 0.0;
  for (int i = 0; i < 2; ++i) {
    const double x = xs[i], x2 = x * x;
    for (int j = 0; j < 2; ++j) {
      const double y = ys[j], y2 = y * y;
      for (int k = 0; k < 2; ++k) {
        const double z = zs[k], z2 = z * z;
        const double r = std::sqrt(x2 + y2 + z2);
        // One logarithm per axis serves two components (the corner sums of
        // g_x, g_y, g_z share them).
        const double lx = log_a_plus_r(x, y2 + z2, r);
        const double ly = log_a_plus_r(y, x2 + z2, r);
        const double lz = log_a_plus_r(z, x2 + y2, r);
        const double sign = ((i + j + k) % 2 == 1) ? 1.0 : -1.0;  // + at (2,2,2): i+j+k = 3
        sz += sign * (x * ly + y * lx - c_atan(x, y, z, r));
        sx += sign * (y * lz + z * ly - c_atan(y, z, x, r));
        sy += sign * (z * lx + x * lz - c_atan(z, x, y, r));
      }
    }
  }
  return -kNewtonG_m3pkgps2 * density_kg_m3 * Eigen::Vector3d(sx, sy, sz);
}

Eigen::Vector3d point_mass_attraction_mps2(const Eigen::Vector3d& c_ned_m, double mass_kg,
                                           const Eigen::Vector3d& dipole_kgm) {
  const double r2 = c_ned_m.squaredNorm();
  if (r2 == 0.0) return Eigen::Vector3d::Zero();
  const double inv_r = 1.0 / std::sqrt(r2);
  const double inv_r3 = inv_r * inv_r * inv_r;
  const Eigen::Vector3d u = c_ned_m * inv_r;
  // Gradient of c/|c|³ applied to the moment: (I − 3ûûᵀ) p / |c|³.
  const Eigen::Vector3d dip = (dipole_kgm - 3.0 * u * u.dot(dipole_kgm)) * inv_r3;
  return kNewtonG_m3pkgps2 * (mass_kg * c_ned_m * inv_r3 + dip);
}

}  // namespace strapgrav
