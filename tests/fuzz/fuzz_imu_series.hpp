/**
 * @file fuzz_imu_series.hpp
 * @brief The check shared by the IMU fuzz targets (imu.csv, IMR, SGB): the
 *        upload validation (check_imu_stream, one pass over a stream), the
 *        reader of an upload in memory (read_imu_bytes) and the processing's
 *        reader of the stored file (read_imu_file) must agree. A file the
 *        validator accepts and the processing refuses (or the other way
 *        round) is the failure the validator exists to prevent
 *        (api/file_validator.hpp).
 */
#pragma once

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "engine/formats/series_check.hpp"
#include "engine/formats/series_files.hpp"
#include "fuzz_support.hpp"

namespace strapgrav::fuzz {

/// Reads `bytes` the three ways; aborts when they disagree on acceptance or on the records.
inline void check_imu_all_ways(const std::string& bytes) {
  SeriesCheck check;
  std::vector<ImuSample> in_memory, from_file;
  const bool checked = fuzz_expect("check_imu_stream", [&] {
    std::istringstream in(bytes);
    check = check_imu_stream(in, "fuzz.imu");
  });
  const bool read = fuzz_expect("read_imu_bytes", [&] { in_memory = read_imu_bytes(bytes, "fuzz.imu"); });
  const std::string path = fuzz_scratch_file(bytes, ".imu");
  const bool read_file = fuzz_expect("read_imu_file", [&] { from_file = read_imu_file(path); });
  fuzz_require(read == read_file, "read_imu_bytes and read_imu_file disagree on acceptance");
  // The validator refuses a file without records; the readers return none.
  const bool usable = read && !in_memory.empty();
  fuzz_require(checked == usable, std::string("validator ") + (checked ? "accepts" : "refuses") +
                                      " what the reader " + (usable ? "reads" : "refuses"));
  if (!read) return;
  fuzz_require(in_memory.size() == from_file.size(), "read_imu_bytes and read_imu_file read different counts");
  for (std::size_t i = 0; i < in_memory.size(); ++i) {
    const ImuSample& s = in_memory[i];
    fuzz_require(std::isfinite(s.time_s) && s.dv_mps.allFinite() && s.dtheta_rad.allFinite(),
                 "reader returned a non-finite sample");
    fuzz_require(i == 0 || s.time_s > in_memory[i - 1].time_s, "reader returned non-increasing times");
    fuzz_require(s.time_s == from_file[i].time_s && s.dv_mps == from_file[i].dv_mps &&
                     s.dtheta_rad == from_file[i].dtheta_rad,
                 "read_imu_bytes and read_imu_file read different samples");
  }
  if (!checked) return;
  fuzz_require(check.records == in_memory.size(), "validator and reader count different records");
  fuzz_require(check.first_time_s == in_memory.front().time_s && check.last_time_s == in_memory.back().time_s,
               "validator and reader see different first/last times");
}

}  // namespace strapgrav::fuzz
