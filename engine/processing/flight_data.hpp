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

#include "engine/core/types.hpp"
#include "engine/formats/gnss_columns.hpp"
#include "engine/processing/processing_config.hpp"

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
  double gnss_time_offset_s = 0.0;  ///< added to the GNSS file's times on reading (the config's)
};

/// How the GNSS file is read: the config's gnss.columns / gnss.delimiter and gnss.time_offset_s.
struct GnssInputOptions {
  GnssCsvLayout csv;           ///< column names and separator of a GNSS CSV
  double time_offset_s = 0.0;  ///< added to every GNSS time as read, before the IMU-week reduction
};

/// The GNSS input options of a processing config (gnss.columns, gnss.delimiter, gnss.time_offset_s).
[[nodiscard]] inline GnssInputOptions gnss_input_options(const ProcessingConfig& c) {
  return {c.gnss_csv, c.gnss_time_offset_s};
}

/**
 * @brief The time base of DESIGN.md: when the IMU carries GPS seconds of
 *        week (its first time below 604800 s) and the GNSS full GPS seconds,
 *        the GNSS times become seconds of the IMU's week (a product's
 *        time_s is in the IMU file's time base). Otherwise unchanged.
 */
void reduce_to_imu_week(std::vector<GnssFix>& gnss, double imu_t0_s);

/// Longest interval between consecutive fixes that with_track_velocity() differences across, s.
inline constexpr double kTrackVelocityMaxGap_s = 10.0;
/// Half the baseline of with_track_velocity()'s differences, s: PPK noise
/// of 2 cm over a 10-s baseline is 0.3 cm/s, well below the 5-cm/s parked
/// threshold (over 2 s it is 1.4 cm/s per axis and splits the parks).
inline constexpr double kTrackVelocityHalfSpan_s = 5.0;

/**
 * @brief The fixes, with a velocity from the positions where a fix has none
 *        (position-only PPK solutions): central differences between the
 *        fixes about kTrackVelocityHalfSpan_s before and after,
 *        v_N = (M + h)·Δφ/Δt, v_E = (N + h)·cos φ·Δλ/Δt, v_D = −Δh/Δt
 *        (shorter at the ends and at gaps longer than kTrackVelocityMaxGap_s;
 *        none for an isolated fix). For finding the parked periods and
 *        aligning in motion only: the filter never takes these as velocity
 *        measurements, they are the positions again.
 */
[[nodiscard]] std::vector<GnssFix> with_track_velocity(const std::vector<GnssFix>& gnss);

/**
 * @brief Loads imu.csv and gnss.csv and checks them.
 * @throws InputError naming the file and line
 */
[[nodiscard]] FlightData load_flight_data(const std::string& imu_path, const std::string& gnss_path,
                                          const FlightDataLimits& limits = {});

/**
 * @brief Loads the IMU and GNSS files and checks them, the GNSS file read
 *        as `gnss_in` says (a CSV export's column map, a known time offset).
 * @throws InputError naming the file and line (or the config field of a mapped column)
 */
[[nodiscard]] FlightData load_flight_data(const std::string& imu_path, const std::string& gnss_path,
                                          const GnssInputOptions& gnss_in, const FlightDataLimits& limits = {});

}  // namespace strapgrav
