/**
 * @file flight_data.hpp
 * @brief One flight's IMU and GNSS recordings loaded and checked for what
 *        the processing relies on: strictly increasing time (the readers),
 *        a regular IMU rate without gaps beyond a tolerance, finite values,
 *        and IMU and GNSS spans that overlap. Every refusal names the file
 *        and line.
 */
#pragma once

#include <string>
#include <vector>

#include "engine/types.hpp"

namespace strapgrav {

/// Limits of the input checks.
struct FlightDataLimits {
  /// Largest IMU interval accepted, as a multiple of the nominal one; a
  /// larger gap is refused (the mechanization would integrate across it).
  double max_gap_factor = 2.5;
  /// Shortest overlap of the IMU and GNSS spans, s.
  double min_overlap_s = 60.0;
};

/// The loaded recordings.
struct FlightData {
  std::vector<ImuSample> imu;    ///< IMU samples, time order
  std::vector<GnssFix> gnss;     ///< GNSS fixes, time order (within the IMU span)
  double imu_dt_s = 0.0;         ///< nominal IMU interval (median)
  bool has_temperature = false;  ///< imu.csv has temp_c
  long gnss_outside = 0;         ///< fixes outside the IMU span, dropped
};

/**
 * @brief Loads imu.csv and gnss.csv and checks them.
 * @throws InputError naming the file and line
 */
[[nodiscard]] FlightData load_flight_data(const std::string& imu_path, const std::string& gnss_path,
                                          const FlightDataLimits& limits = {});

}  // namespace strapgrav
