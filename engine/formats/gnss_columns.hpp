/**
 * @file gnss_columns.hpp
 * @brief The layout of a GNSS CSV export whose columns are not named as
 *        gnss.csv's (DESIGN.md): GrafNav / Inertial Explorer and Waypoint
 *        exports are user-configured text, so the processing config's
 *        `gnss.columns` maps our column names to the file's, and
 *        `gnss.delimiter` names the field separator.
 *
 * ```
 * "gnss": {"columns": {"time_s": "GPSTime", "lat_deg": "Latitude", "lon_deg": "Longitude",
 *                      "h_m": "H-Ell", "vn_mps": "VNorth", "ve_mps": "VEast", "vd_mps": "VDown"},
 *          "delimiter": "tab"}
 * ```
 * Keys are gnss.csv's column names (a column not mapped keeps its own name);
 * values are the file's header names. Units stay those of gnss.csv (degrees,
 * metres, m/s, seconds; down velocity positive down). An unknown key is an
 * error naming it.
 */
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/formats/json_reader.hpp"

namespace strapgrav {

/// gnss.csv's columns in order (DESIGN.md): the keys a column map may have.
[[nodiscard]] const std::vector<std::string>& gnss_csv_column_names();

/// How a GNSS CSV file names its columns and separates its fields.
struct GnssCsvLayout {
  /// Our column name → the file's (only the renamed ones).
  std::map<std::string, std::string> columns;
  /// Field separator: ',', ';', '|', '\t', or ' ' for runs of blanks and tabs.
  char delimiter = ',';

  /// True for gnss.csv itself (no renamed column, comma separated).
  [[nodiscard]] bool is_default() const { return columns.empty() && delimiter == ','; }
  /// The file's name of our column `ours`.
  [[nodiscard]] std::string file_column(const std::string& ours) const;
  /// Where the file's name of `ours` comes from, for messages: the config
  /// field ("config gnss.columns.time_s") for a mapped column, else empty.
  [[nodiscard]] std::string origin(const std::string& ours) const;
};

/**
 * @brief Reads `columns` and `delimiter` from the config's "gnss" object
 *        (other keys are the caller's).
 * @throws InputError naming the field: an unknown column key (with the
 *         nearest known name), an empty name, an unknown delimiter
 */
[[nodiscard]] GnssCsvLayout gnss_csv_layout_from_json(JsonObject& gnss);

/// The delimiter as the config spells it: ",", ";", "|", "tab", "space".
[[nodiscard]] std::string delimiter_name(char delimiter);

/// Writes `columns` (when any) and `delimiter` into the config's "gnss" object.
void add_to_json(const GnssCsvLayout& layout, nlohmann::json& gnss);

}  // namespace strapgrav
