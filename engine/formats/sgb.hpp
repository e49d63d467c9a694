/**
 * @file sgb.hpp
 * @brief SGB, strapgrav's binary IMU format: the samples of imu.csv as
 *        little-endian float64, read at disk speed.
 *
 * Header, 64 bytes:
 *
 * | offset | type | field |
 * |---|---|---|
 * | 0 | char[8] | `STRAPSGB` |
 * | 8 | uint32 | format version (1) |
 * | 12 | uint32 | header size, bytes (64; a reader skips what it does not know) |
 * | 16 | uint32 | record size, bytes (64) |
 * | 20 | uint32 | flags: bit 0 — the temperature field holds the sensor temperature |
 * | 24 | uint64 | number of records (0: unknown, read to the end) |
 * | 32 | float64 | nominal data rate, Hz (0: unknown) |
 * | 40 | char[24] | IMU name or serial, NUL-padded |
 *
 * Records, 64 bytes: time_s, dvx_mps, dvy_mps, dvz_mps, dthx_rad, dthy_rad,
 * dthz_rad, temp_c, each float64: the increments over the interval that
 * ends at time_s, body FRD, exactly the columns of imu.csv (temp_c NaN when
 * absent). Every value written reads back bit-exactly.
 */
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/types.hpp"
#include "engine/formats/byte_source.hpp"

namespace strapgrav {

/// SGB header size (version 1), bytes.
inline constexpr std::size_t kSgbHeaderBytes = 64;
/// SGB record size, bytes.
inline constexpr std::size_t kSgbRecordBytes = 64;
/// The SGB version this code writes.
inline constexpr std::uint32_t kSgbVersion = 1;

/// The SGB header fields.
struct SgbHeader {
  std::uint32_t version = kSgbVersion;  ///< format version
  bool has_temperature = false;         ///< temp_c holds the sensor temperature
  std::uint64_t records = 0;            ///< number of records (0: unknown)
  double rate_hz = 0.0;                 ///< nominal rate (0: unknown)
  std::string imu;                      ///< name or serial (up to 23 characters)
};

/// True when the first bytes are an SGB header.
[[nodiscard]] bool looks_like_sgb(const char* data, std::size_t size);

/**
 * @brief Streaming SGB reader (large reads, no per-record allocation).
 *        Checks what the numerical core relies on, as the CSV reader does:
 *        finite increments, strictly increasing time. Errors name the file
 *        and the record.
 */
class SgbReader {
 public:
  /// @throws InputError naming the file (cannot open, not SGB, bad header)
  explicit SgbReader(const std::string& path);
  /// Reads from any byte source (an upload being validated); errors name `name`.
  SgbReader(ByteSource read, std::string name);
  /// Next sample; false at the end. @throws InputError "file: SGB record N: …"
  bool next(ImuSample& s);
  /// Appends every sample of the next block (up to 8 MiB of records) to
  /// `out`, decoded where they lie in the block; false at the end. The
  /// checks and errors are next()'s: the fast path of read_sgb.
  bool next_block(std::vector<ImuSample>& out);
  /// The header.
  [[nodiscard]] const SgbHeader& header() const { return header_; }

 private:
  bool fill();
  /// The end of the source: a truncated record or a record count short of the header's is an error.
  void check_end() const;
  ByteSource read_;
  std::string path_;
  SgbHeader header_;
  std::vector<char> buf_;
  std::size_t pos_ = 0, end_ = 0;
  std::uint64_t index_ = 0;
  double last_t_ = -1e300;
};

/// Reads a whole SGB file.
[[nodiscard]] std::vector<ImuSample> read_sgb(const std::string& path, SgbHeader* header = nullptr);

/// Reads SGB bytes held in memory; errors name `name`.
[[nodiscard]] std::vector<ImuSample> read_sgb_bytes(const std::string& bytes, const std::string& name,
                                                    SgbHeader* header = nullptr);

/// Writes samples as SGB (the header's records count is set to theirs).
void write_sgb(SgbHeader header, const std::vector<ImuSample>& samples, const std::string& path);

}  // namespace strapgrav
