/**
 * @file fuzz_gnss_series.hpp
 * @brief The check shared by the GNSS fuzz targets (gnss.csv and its column
 *        maps, RTKLIB .pos): the upload validation (check_gnss_stream), the
 *        reader of an upload in memory (read_gnss_bytes) and the
 *        processing's reader of the stored file (read_gnss_file) must agree
 *        on acceptance and on the fixes, and every fix read must hold what
 *        the numerical core relies on (finite, latitude in range,
 *        increasing time, positive σ where given).
 */
#pragma once

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "engine/formats/series_check.hpp"
#include "engine/formats/series_files.hpp"
#include "fuzz_support.hpp"

namespace strapgrav::fuzz {

/// True when every present component of `v` is positive (NaN: absent).
inline bool positive_where_given(const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i)
    if (!std::isnan(v[i]) && !(v[i] > 0 && std::isfinite(v[i]))) return false;
  return true;
}

/// Reads `bytes` the three ways with `pos` and `layout`; aborts when they disagree or a fix is unusable.
inline void check_gnss_all_ways(const std::string& bytes, const PosReadOptions& pos, const GnssCsvLayout& layout) {
  SeriesCheck check;
  std::vector<GnssFix> in_memory, from_file;
  const bool checked = fuzz_expect("check_gnss_stream", [&] {
    std::istringstream in(bytes);
    check = check_gnss_stream(in, "fuzz.gnss", pos, layout);
  });
  const bool read = fuzz_expect("read_gnss_bytes", [&] {
    in_memory = read_gnss_bytes(bytes, "fuzz.gnss", pos, nullptr, layout);
  });
  const std::string path = fuzz_scratch_file(bytes, ".gnss");
  const bool read_file = fuzz_expect("read_gnss_file", [&] {
    from_file = read_gnss_file(path, pos, nullptr, layout);
  });
  fuzz_require(read == read_file, "read_gnss_bytes and read_gnss_file disagree on acceptance");
  const bool usable = read && !in_memory.empty();
  fuzz_require(checked == usable, std::string("validator ") + (checked ? "accepts" : "refuses") +
                                      " what the reader " + (usable ? "reads" : "refuses"));
  if (!read) return;
  fuzz_require(in_memory.size() == from_file.size(), "read_gnss_bytes and read_gnss_file read different counts");
  for (std::size_t i = 0; i < in_memory.size(); ++i) {
    const GnssFix& f = in_memory[i];
    fuzz_require(std::isfinite(f.time_s) && std::isfinite(f.lat_rad) && std::isfinite(f.lon_rad) &&
                     std::isfinite(f.h_m),
                 "reader returned a non-finite fix");
    fuzz_require(std::abs(f.lat_rad) <= std::numbers::pi / 2, "reader returned a latitude beyond ±90°");
    fuzz_require(i == 0 || f.time_s > in_memory[i - 1].time_s, "reader returned non-increasing times");
    fuzz_require(positive_where_given(f.sigma_pos_ned_m) && positive_where_given(f.sigma_vel_ned_mps),
                 "reader returned a σ that is not positive");
    fuzz_require(f.time_s == from_file[i].time_s && f.lat_rad == from_file[i].lat_rad &&
                     f.lon_rad == from_file[i].lon_rad && f.h_m == from_file[i].h_m,
                 "read_gnss_bytes and read_gnss_file read different fixes");
  }
  if (!checked) return;
  fuzz_require(check.records == in_memory.size(), "validator and reader count different fixes");
  fuzz_require(check.first_time_s == in_memory.front().time_s && check.last_time_s == in_memory.back().time_s,
               "validator and reader see different first/last times");
}

}  // namespace strapgrav::fuzz
