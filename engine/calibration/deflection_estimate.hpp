/**
 * @file deflection_estimate.hpp
 * @brief The deflection of the vertical at the lab site, estimated from the
 *        horizontal ("level") poses of a calibration session: what the true
 *        specific force of a hold needs (METHODS.md, "Thermal calibration",
 *        steps 2–3).
 *
 * (2)–(3) Samples and their errors. Every hold of the pose log (poses.csv)
 * is averaged over its window minus a guard
 * (engine/calibration/static_detection.hpp: whole blocks, the whole hold);
 * the true specific force of a hold with
 * attitude C_b^n (roll, pitch, yaw from the table angles) is
 * f = C_n^b·g·(ξ, η, −1)ᵀ/√(1 + ξ² + η²), which needs the deflection
 * (ξ, η) (1″ ≈ 4.8 µg on the horizontal sensors). It is estimated by least
 * squares from the horizontal ("level") poses — upright at the table azimuth
 * and turned by 180°, and upside down about either table axis — with, per
 * temperature and repetition, a bias b and an up/down term c (the
 * cross-coupling of the vertical reading) on each horizontal sensor:
 *
 *   f̄_{p,h} = b_h + c_h·σ_p + [C_n^b,p · g(ξ, η, −1)ᵀ/n]_h,   h ∈ {x, y},
 *
 * σ_p = +1 upright, −1 upside down (c only where both occur); turning by
 * 180° flips the deflection terms and not the biases, which separates them.
 * The true rate is C_n^b·ω_ie^n. Error = measured − true, per triad.
 */
#pragma once

#include <vector>

#include "engine/calibration/pose_average.hpp"
#include "engine/core/types.hpp"

namespace strapgrav {

/// Result of the deflection adjustment.
struct DeflectionEstimate {
  bool estimated = false;      ///< false: assumed zero
  double xi_rad = 0.0;         ///< ξ, north–south component
  double eta_rad = 0.0;        ///< η, east–west component
  double sigma_xi_rad = kNaN;  ///< 1-σ
  double sigma_eta_rad = kNaN; ///< 1-σ
  int level_poses = 0;         ///< horizontal poses used
  int groups = 0;              ///< temperature/repetition groups (bias sets)
  double rms_residual_mps2 = kNaN;  ///< RMS residual of the adjustment
};

/**
 * @brief Estimates (ξ, η) from the "level" poses (see the file comment).
 * @throws InputError when the poses do not separate the deflection from the biases
 */
[[nodiscard]] DeflectionEstimate estimate_deflection(const std::vector<PoseAverage>& poses, double gravity_mps2);

}  // namespace strapgrav
