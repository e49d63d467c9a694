/**
 * @file prism.hpp
 * @brief Gravitational attraction of a homogeneous right rectangular prism
 *        (closed form, all three components) and of a point mass with its
 *        dipole moment: the building blocks of the residual terrain model.
 *
 * Frame: local north-east-down (NED) axes with the evaluation point at the
 * origin, so the returned vector is the attraction g = Gρ ∫ r′/|r′|³ dV
 * (pointing from the point towards the mass), in m/s². A mass below the
 * point (z > 0) gives g_down > 0 and a mass to the north g_north > 0: the
 * sign of strapgrav's gravity disturbance δg (DESIGN.md, "δg = g − γ, NED;
 * dgd > 0 means gravity stronger than normal"), so terrain effects add to δg
 * as they are.
 */
#pragma once

#include <Eigen/Core>

namespace strapgrav {

/// Newtonian constant of gravitation, m³ kg⁻¹ s⁻² (CODATA 2018).
inline constexpr double kNewtonG_m3pkgps2 = 6.67430e-11;

/// A prism's extent relative to the evaluation point, m (x north, y east, z down).
struct PrismBounds {
  double x1_m, x2_m;  ///< north extent, x1 < x2
  double y1_m, y2_m;  ///< east extent, y1 < y2
  double z1_m, z2_m;  ///< down extent, z1 < z2 (z1 is the top of the prism)
};

/**
 * @brief Attraction of a homogeneous prism at the origin, NED, m/s².
 *
 * Nagy, Papp & Benedek (2000), "The gravitational potential and its
 * derivatives for the prism", J. Geodesy 74: 552–560, eqs. (9)–(11) in the
 * form g_z = −Gρ |||x ln(y+r) + y ln(x+r) − z arctan(xy/(zr))||| and its
 * cyclic permutations for g_x, g_y, ||| ||| the sum over the eight corners
 * with the sign of the product of the limits (+ upper, − lower). Singular
 * cases (the point on an edge line or a face plane, or inside): every
 * singular logarithm or arctangent is multiplied by a coordinate that is zero
 * there, and the limit 0·ln 0 = 0·arctan(·/0) = 0 is taken (Nagy et al. 2000,
 * §3); ln(a + r) for a < 0 is evaluated as ln((b² + c²)/(r − a)) to avoid the
 * cancellation of a + r. The antiderivative is continuous, so the formula
 * holds for points on the faces and inside as well (tested by splitting).
 *
 * @param p the prism relative to the point, m
 * @param density_kg_m3 density (negative for a mass deficit), kg/m³
 */
[[nodiscard]] Eigen::Vector3d prism_attraction_mps2(const PrismBounds& p, double density_kg_m3);

/**
 * @brief Attraction of a point mass with a dipole moment, NED, m/s²: the
 *        first two terms of the multipole expansion of a small body about
 *        its reference point c, g ≈ G [m c/|c|³ + (I − 3 ĉĉᵀ) p/|c|³]
 *        (p = Σ mᵢ δᵢ, the first moment about c).
 * @param c_ned_m the reference point relative to the evaluation point, m
 * @param mass_kg the body's (signed) mass, kg
 * @param dipole_kgm the first mass moment about c, kg·m (zero: plain point mass)
 */
[[nodiscard]] Eigen::Vector3d point_mass_attraction_mps2(const Eigen::Vector3d& c_ned_m, double mass_kg,
                                                         const Eigen::Vector3d& dipole_kgm = Eigen::Vector3d::Zero());

}  // namespace strapgrav
