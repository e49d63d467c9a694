/**
 * @file adjustment.hpp
 * @brief Constants shared by the least-squares adjustments of the
 *        calibration (BSC/BSSC, thermal, deflection of the vertical).
 */
#pragma once

namespace strapgrav::detail {

/// Smallest accepted σ of a static average (noise-free data) when it
/// weights an adjustment, m/s².
inline constexpr double kMinSigma_mps2 = 1e-10;
/// Significance of an estimated gyro bias that the corrections apply, in σ
/// (some |b_g,i| > 3σ).
inline constexpr double kGyroSignificance = 3.0;

}  // namespace strapgrav::detail
