/**
 * @file series_files.hpp
 * @brief IMU and GNSS files in every supported format, recognised by their
 *        content (magic bytes or header line), never by their name
 *        (DESIGN.md "Field formats"): IMU as imu.csv, Waypoint IMR or SGB;
 *        GNSS as gnss.csv or RTKLIB .pos.
 *
 * A file that matches no format is refused with what was tried and what its
 * first line holds ("found columns: …", "binary, 512-byte header `$IMURAW`",
 * "tab-separated"), and an IMU file given where the GNSS file belongs (or
 * the other way round) is named as such.
 */
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "engine/core/types.hpp"
#include "engine/formats/gnss_columns.hpp"
#include "engine/formats/rtklib_pos.hpp"

namespace strapgrav {

/// IMU file formats.
enum class ImuFormat {
  kCsv,  ///< imu.csv (DESIGN.md)
  kImr,  ///< Waypoint / Inertial Explorer IMR
  kSgb,  ///< strapgrav binary
};

/// GNSS file formats.
enum class GnssFormat {
  kCsv,         ///< gnss.csv (DESIGN.md)
  kRtklibPos,   ///< RTKLIB .pos
};

/// Bytes of a file's start that detection looks at.
inline constexpr std::size_t kDetectBytes = 4096;

/// Format names as the command line spells them ("csv", "imr", "sgb", "pos").
[[nodiscard]] std::string to_string(ImuFormat f);
/// @copydoc to_string(ImuFormat)
[[nodiscard]] std::string to_string(GnssFormat f);
/// The IMU format named `name` (csv, imr, sgb); InputError naming `field` otherwise.
[[nodiscard]] ImuFormat imu_format_from_string(const std::string& name, const std::string& field);

/// What a file's first bytes hold, in words, for error messages.
[[nodiscard]] std::string describe_content(std::string_view head);

/// The IMU format of a file starting with `head`; InputError naming `name` when none matches.
[[nodiscard]] ImuFormat detect_imu_format(std::string_view head, const std::string& name);
/**
 * @brief The GNSS format of a file starting with `head`; InputError naming
 *        `name` when none matches. With a `layout` other than gnss.csv's
 *        (the config's gnss.columns / gnss.delimiter), a text file that is
 *        neither .pos nor an IMU file is taken as a CSV of that layout, so
 *        that its reader names the mapped column it lacks.
 */
[[nodiscard]] GnssFormat detect_gnss_format(std::string_view head, const std::string& name,
                                            const GnssCsvLayout& layout = {});

/// The IMU format of a file, from its first bytes; InputError naming the file when none matches.
[[nodiscard]] ImuFormat imu_format_of_file(const std::string& path);
/// The GNSS format of a file, from its first bytes; InputError naming the file when none matches.
[[nodiscard]] GnssFormat gnss_format_of_file(const std::string& path, const GnssCsvLayout& layout = {});

/// Reads an IMU file of any format; `format` (if given) gets the one found.
[[nodiscard]] std::vector<ImuSample> read_imu_file(const std::string& path, ImuFormat* format = nullptr);
/// Reads IMU bytes held in memory (an upload); errors name `name`.
[[nodiscard]] std::vector<ImuSample> read_imu_bytes(const std::string& bytes, const std::string& name,
                                                    ImuFormat* format = nullptr);
/// Reads a GNSS file of any format (a CSV of `layout`); `format` (if given) gets the one found.
[[nodiscard]] std::vector<GnssFix> read_gnss_file(const std::string& path, const PosReadOptions& pos = {},
                                                  GnssFormat* format = nullptr, const GnssCsvLayout& layout = {});
/// Reads GNSS bytes held in memory (an upload); errors name `name`.
[[nodiscard]] std::vector<GnssFix> read_gnss_bytes(const std::string& bytes, const std::string& name,
                                                   const PosReadOptions& pos = {}, GnssFormat* format = nullptr,
                                                   const GnssCsvLayout& layout = {});

/**
 * @brief Writes IMU samples in a format: CSV (with temp_c when any sample
 *        has a temperature), SGB, or IMR with scale factors fine enough for
 *        navigation-grade data (2⁻³³ rad and 2⁻²⁷ m/s per count), the
 *        rate of the samples and their times as GPS seconds of the week.
 */
void write_imu_file(const std::string& path, ImuFormat format, const std::vector<ImuSample>& samples);

}  // namespace strapgrav
