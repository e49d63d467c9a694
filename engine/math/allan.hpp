/**
 * @file allan.hpp
 * @brief Overlapping Allan deviation of a rate series (IEEE Std 952-1997,
 *        Annex C; IEEE Std 1293-2018, §C), the standard tool for identifying
 *        the noise terms of inertial sensors: white noise (ARW/VRW, slope
 *        −1/2), bias instability (flat floor), rate random walk (slope +1/2).
 *
 * Reading the curve (El-Sheimy, Hou & Niu, "Analysis and modeling of
 * inertial sensors using Allan variance", IEEE T-IM 57(1), 2008):
 *  - white noise of density N:      σ(τ) = N / √τ        (read at τ = 1 s)
 *  - bias instability B (flicker):  σ(τ) = √(2 ln2 / π) · B ≈ 0.664 · B
 *  - rate random walk K:            σ(τ) = K · √(τ / 3)
 */
#pragma once

#include <cstddef>
#include <vector>

namespace strapgrav {

/// √(2 ln 2 / π): ratio of the flat Allan-deviation floor of flicker (1/f)
/// noise to the bias instability B of data sheets (IEEE Std 952, Table C.2).
inline constexpr double kFlickerAdevPerBiasInstability = 0.66428247026796;

/// One point of an Allan-deviation curve.
struct AllanPoint {
  double tau_s;          ///< averaging time τ = m·dt, s
  double adev;           ///< Allan deviation σ(τ), in the units of the rate
  std::size_t clusters;  ///< number of non-overlapping clusters ⌊N/m⌋; the
                         ///< relative 1-σ uncertainty of σ(τ) is roughly
                         ///< 1/√(2(clusters − 1)) (El-Sheimy et al. 2008, eq. 12)
};

/**
 * @brief Overlapping Allan deviation of a series of rates (e.g. the increments
 *        of an IMU divided by dt).
 *
 * With θ_k = dt·Σ_{i<k} y_i (θ_0 = 0) the cumulative sum of the rates, and
 * m the cluster size (τ = m·dt),
 *
 *   σ²(τ) = 1 / (2 τ² (N − 2m + 1)) · Σ_{k=0}^{N−2m} (θ_{k+2m} − 2θ_{k+m} + θ_k)²
 *
 * (IEEE Std 952-1997, eq. C.7, overlapping estimator), computed in O(N) per τ
 * from the cumulative sum. The mean rate is removed before summing (σ² is
 * invariant to a constant rate) and the sum is accumulated in long double,
 * so that long series lose no precision.
 *
 * Cluster sizes m are spaced logarithmically, @p points_per_decade per decade,
 * from m = 1 to m = ⌊(N − 1)/2⌋, each integer m at most once.
 *
 * @param rate  the rate samples y_k (any unit), equally spaced
 * @param dt_s  sample interval, s (> 0)
 * @param points_per_decade  density of the τ grid (≥ 1)
 * @return the curve, τ ascending; empty when the series has fewer than 3 samples
 * @throws std::invalid_argument if dt_s ≤ 0 (or not finite) or points_per_decade < 1
 */
[[nodiscard]] std::vector<AllanPoint> allan_deviation(const std::vector<double>& rate, double dt_s,
                                                      int points_per_decade = 10);

/**
 * @brief Overlapping Allan deviation at one cluster size m (τ = m·dt), same
 *        estimator as allan_deviation().
 * @throws std::invalid_argument if m < 1, 2m > N, or dt_s ≤ 0
 */
[[nodiscard]] AllanPoint allan_deviation_at(const std::vector<double>& rate, double dt_s,
                                            std::size_t m);

}  // namespace strapgrav
