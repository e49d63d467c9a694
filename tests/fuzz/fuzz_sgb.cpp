/**
 * @file fuzz_sgb.cpp
 * @brief libFuzzer target: IMU files as SGB (engine/formats/sgb.hpp): the 64-byte header, longer headers skipped, record count, 64-byte records.
 *        The bytes go through format detection as an upload does, then
 *        every IMU reader (fuzz_imu_series.hpp), so the seeds
 *        (corpus/fuzz_sgb/) steer it to this format.
 */
#include <cstddef>
#include <cstdint>

#include "fuzz_imu_series.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  strapgrav::fuzz::check_imu_all_ways(strapgrav::fuzz::fuzz_bytes(data, size));
  return 0;
}
