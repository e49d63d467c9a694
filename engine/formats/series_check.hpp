/**
 * @file series_check.hpp
 * @brief Reading an IMU or GNSS file once from a stream, in every format
 *        series_files.hpp knows, with the processing's own record checks,
 *        without keeping its samples: the upload validation of the service
 *        (a file the processing could not read is refused when it arrives).
 */
#pragma once

#include <cstddef>
#include <istream>
#include <string>

#include "engine/formats/series_files.hpp"

namespace strapgrav {

/// What a check of a whole IMU or GNSS stream found.
struct SeriesCheck {
  std::string format;        ///< "csv", "imr", "sgb" or "pos" (to_string of the format found)
  std::size_t records = 0;   ///< samples or fixes read
  double first_time_s = 0;   ///< time of the first record (the file's time base)
  double last_time_s = 0;    ///< time of the last record
};

/**
 * @brief Reads an IMU stream to its end: format by content (csv, IMR, SGB),
 *        each record decoded and checked as read_imu_file does (finite,
 *        increasing time), at most one block in memory.
 * @throws InputError naming `name`: no format matched (with what was
 *        found), a bad record (its line or record number), no records
 */
[[nodiscard]] SeriesCheck check_imu_stream(std::istream& in, const std::string& name);

/**
 * @brief Reads a GNSS stream to its end: format by content (csv, RTKLIB
 *        .pos with `pos` as the processing reads it), every fix checked.
 * @param layout how a CSV export names its columns and separates its fields
 *        (the processing config's gnss.columns / gnss.delimiter)
 * @throws InputError as check_imu_stream
 */
[[nodiscard]] SeriesCheck check_gnss_stream(std::istream& in, const std::string& name, const PosReadOptions& pos = {},
                                            const GnssCsvLayout& layout = {});

}  // namespace strapgrav
