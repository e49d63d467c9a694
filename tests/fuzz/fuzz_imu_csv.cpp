/**
 * @file fuzz_imu_csv.cpp
 * @brief libFuzzer target: IMU files as imu.csv (DESIGN.md): header names, numbers, finite values, increasing time.
 *        The bytes go through format detection as an upload does, then
 *        every IMU reader (fuzz_imu_series.hpp), so the seeds
 *        (corpus/fuzz_imu_csv/) steer it to this format.
 */
#include <cstddef>
#include <cstdint>

#include "fuzz_imu_series.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  strapgrav::fuzz::check_imu_all_ways(strapgrav::fuzz::fuzz_bytes(data, size));
  return 0;
}
