/**
 * @file imu_units.hpp
 * @brief Whether an IMU record holds what imu.csv says it holds: velocity
 *        increments in m/s and angle increments in rad over each sample's
 *        interval. Rates given where increments belong, g where m/s belongs,
 *        or degrees where radians belong all parse as numbers and would be
 *        processed into nonsense; the physics of a flight tells them apart.
 *
 * Over 1-s blocks, the mean specific force |ΣΔv|/ΣΔt of an aircraft is
 * within 0.5–2 g whatever it does (1 g parked and in level flight, 1.2–1.5 g
 * in turns), and its mean rotation rate |ΣΔθ|/ΣΔt stays below 1 rad/s
 * (57°/s sustained) in at least 90 % of the blocks. Increments read as
 * rates are 1/dt too large (300× at 300 Hz), g units 9.8× too small,
 * degrees 57× too large.
 */
#pragma once

#include <string>
#include <vector>

#include "engine/core/types.hpp"

namespace strapgrav {

/// The record's 1-s statistics the units are judged by.
struct ImuUnitsStatistics {
  double median_specific_force_mps2 = 0;  ///< median over 1-s blocks of |ΣΔv|/ΣΔt
  double p90_rotation_rate_radps = 0;     ///< 90th percentile over 1-s blocks of |ΣΔθ|/ΣΔt
  std::size_t blocks = 0;                 ///< 1-s blocks measured
};

/// Lowest plausible median 1-s specific force of a flight, m/s² (0.5 g).
inline constexpr double kMinFlightSpecificForce_mps2 = 0.5 * 9.80665;
/// Highest plausible median 1-s specific force of a flight, m/s² (2 g).
inline constexpr double kMaxFlightSpecificForce_mps2 = 2.0 * 9.80665;
/// Highest plausible 90th-percentile 1-s rotation rate of a flight, rad/s.
inline constexpr double kMaxFlightRotationRate_radps = 1.0;

/// The 1-s block statistics of a record (samples of increasing time).
[[nodiscard]] ImuUnitsStatistics imu_units_statistics(const std::vector<ImuSample>& imu);

/**
 * @brief Refuses a record whose increments cannot be m/s and rad.
 * @throws InputError naming `name`, what was measured and what it looks
 *         like (accelerations or g for dv, rates or degrees for dθ)
 */
void check_imu_units(const std::vector<ImuSample>& imu, const std::string& name);

}  // namespace strapgrav
