/**
 * @file fuzz_imr.cpp
 * @brief libFuzzer target: IMU files as Waypoint IMR (engine/formats/imr.hpp): the 512-byte header, byte order, scale factors, increments or rates, legacy versions, 32-byte records.
 *        The bytes go through format detection as an upload does, then
 *        every IMU reader (fuzz_imu_series.hpp), so the seeds
 *        (corpus/fuzz_imr/) steer it to this format.
 */
#include <cstddef>
#include <cstdint>

#include "fuzz_imu_series.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  strapgrav::fuzz::check_imu_all_ways(strapgrav::fuzz::fuzz_bytes(data, size));
  return 0;
}
