/**
 * @file imr.hpp
 * @brief Waypoint / Inertial Explorer IMR raw IMU files.
 *
 * Layout (Waypoint "IMR File" format; LESSONS.md): a 512-byte header, packed,
 * then 32-byte records.
 *
 * | offset | type | field |
 * |---|---|---|
 * | 0 | char[8] | `$IMURAW\0` |
 * | 8 | int8 | byte order: 0 Intel (little endian), 1 Motorola (big endian) |
 * | 9 | float64 | version number |
 * | 17 | int32 | 1: gyro records are angle increments, 0: angular rates |
 * | 21 | int32 | 1: accelerometer records are velocity increments, 0: accelerations |
 * | 25 | float64 | data rate, Hz |
 * | 33 | float64 | gyro scale factor: deg (increments) or deg/s (rates) per count |
 * | 41 | float64 | accelerometer scale factor: m/s (increments) or m/s² (rates) per count |
 * | 49 | int32 | time tags: 0 unknown (taken as GPS), 1 UTC, 2 GPS |
 * | 53 | int32 | 0 unknown, 1 receiver time, 2 corrected time |
 * | 57 | float64 | time-tag bias, s (added to every time tag) |
 * | 65 | char[32] | IMU name |
 * | 97 | uint8[4] | reserved |
 * | 101 | char[32] | program name |
 * | 133 | char[12] | creation time |
 * | 145 | bool | lever arm valid |
 * | 146 | int32[3] | lever arm x, y, z, mm (IMU axes) |
 * | 158 | | reserved to 512 |
 *
 * Records: float64 GPS seconds of the week, int32 gyro x, y, z counts, int32
 * accelerometer x, y, z counts, in the byte order of the header. IMR body
 * axes are x right, y forward, z up (RFU); strapgrav's are FRD, so
 * FRD = (y, x, −z) of the IMR axes, for both sensors.
 *
 * Increments are the increments over the interval that ends at the time tag
 * (DESIGN.md). Rates are read as covering the interval from their time tag
 * to the next (LESSONS.md: instantaneous rates at t_k cover [t_k, t_k+1]):
 * the sample ending at t_k+1 is rate_k × (t_k+1 − t_k); the last rate record
 * has no interval and is dropped.
 *
 * The legacy variant: files of version < 8.0 leave the fields from offset 49
 * on undefined (older writers filled them with anything); for them the time
 * tags are GPS, there is no time-tag bias and no lever arm.
 *
 * UTC time tags become GPS time by adding the GPS−UTC leap seconds (18 s
 * since 2017-01-01; the file has no date to look them up by).
 */
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/types.hpp"
#include "engine/formats/byte_source.hpp"

namespace strapgrav {

/// Size of the IMR header, bytes.
inline constexpr std::size_t kImrHeaderBytes = 512;
/// Size of one IMR record, bytes.
inline constexpr std::size_t kImrRecordBytes = 32;
/// GPS − UTC, s, since 2017-01-01 (IERS Bulletin C).
inline constexpr double kGpsMinusUtc2017_s = 18.0;

/// The header fields strapgrav uses or writes.
struct ImrHeader {
  bool big_endian = false;          ///< Motorola byte order
  double version = 8.9;             ///< format version
  bool gyro_increments = true;      ///< angle increments (else rates)
  bool accel_increments = true;     ///< velocity increments (else accelerations)
  double rate_hz = 0.0;             ///< data rate
  double gyro_scale = 0.0;          ///< deg or deg/s per count
  double accel_scale = 0.0;         ///< m/s or m/s² per count
  int time_type = 2;                ///< 0 unknown, 1 UTC, 2 GPS
  int time_source = 0;              ///< 0 unknown, 1 receiver, 2 corrected
  double time_tag_bias_s = 0.0;     ///< added to every time tag
  std::string imu_name;             ///< up to 31 characters
  std::string program_name;         ///< up to 31 characters
  bool lever_arm_valid = false;     ///< lever arm given
  Eigen::Vector3i lever_arm_mm = Eigen::Vector3i::Zero();  ///< IMU axes, mm
  /// True for the legacy variant (version < 8): fields from offset 49 undefined.
  [[nodiscard]] bool legacy() const { return version < 8.0; }
};

/// True when the first bytes are an IMR header (`$IMURAW\0`).
[[nodiscard]] bool looks_like_imr(const char* data, std::size_t size);

/// Receives each sample a streaming reader decodes.
using ImuSampleSink = std::function<void(const ImuSample&)>;

/**
 * @brief Decodes an IMR byte stream record by record, at most one 4-MiB block in
 *        memory, handing each sample to `sink`: the one decoding path of
 *        read_imr, read_imr_bytes and the upload validation. Errors as
 *        read_imr's, naming `name`.
 * @return the header
 */
ImrHeader scan_imr(const ByteSource& read, const std::string& name, const ImuSampleSink& sink);

/// An IMR file read whole: its header and its samples (FRD, SI, GPS seconds of week).
struct ImrFile {
  ImrHeader header;              ///< as read
  std::vector<ImuSample> samples;  ///< increments ending at time_s
};

/**
 * @brief Reads an IMR file. InputError naming the file and the record on a
 *        bad header (magic, byte order, scale factors, rate), a truncated
 *        record, non-finite or non-increasing time tags.
 */
[[nodiscard]] ImrFile read_imr(const std::string& path);

/// Reads IMR bytes held in memory; errors name `name`.
[[nodiscard]] ImrFile read_imr_bytes(const std::string& bytes, const std::string& name);

/**
 * @brief Writes samples as IMR with the header's scale factors and
 *        increment/rate flags: counts are the increments (or rates) divided
 *        by the scale factor, rounded to the nearest integer (InputError when
 *        a count exceeds int32; mixed increment/rate flags are not written).
 *        Written little endian; the time tags are the samples' times (rates:
 *        the start of each interval, and one closing record).
 */
void write_imr(const ImrHeader& header, const std::vector<ImuSample>& samples, const std::string& path);

}  // namespace strapgrav
