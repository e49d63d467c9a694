/**
 * @file product_metadata.hpp
 * @brief product.json, the metadata of a gravity product beside its
 *        gravity.csv (DESIGN.md "Field formats, time base and products"):
 *        gravity.csv stays plain CSV, and what a user needs to interpret it
 *        — the software, the filter, the normal-gravity model, the datum and
 *        time base, the drift correction, the adjustment, the columns with
 *        their units and the SHA-256 of every input — is here, and is
 *        repeated in the headers of the exports (XYZ, GeoJSON).
 *
 * ```
 * {"format": "strapgrav-product", "version": 1,
 *  "software": {"name": "strapgrav", "version": "0.1.0"},
 *  "product": {"file": "gravity.csv", "quantity": "…"},
 *  "filter": {"type": "gaussian-lowpass", "length_s": 120, "output_rate_hz": 1, "definition": "…"},
 *  "normal_gravity": {"model": "WGS84 normal gravity, closed form … (GeographicLib::NormalGravity::WGS84 …)"},
 *  "datum": {"horizontal": "…", "height": "WGS84 ellipsoidal height", "time_base": "…"},
 *  "drift_correction": {"applied": false, "drift_mgal_per_h": 0.04},
 *  "adjustment": {"applied": false}            // or the crossover adjustment's model, datum, unit
 *  "columns": [{"name": "time_s", "unit": "s", "meaning": "…"}, …],
 *  "inputs": [{"role": "imu", "file": "…", "format": "csv", "sha256": "…"}, …]}
 * ```
 * A member that the producer did not know is `null` (e.g. the software of a
 * product written without a version); a product without product.json (made
 * before it existed) reads as every member unknown except the columns,
 * which are gravity.csv's contract.
 */
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/types.hpp"

namespace strapgrav {

/// One column of gravity.csv: name, unit and what it holds.
struct ProductColumn {
  std::string name;     ///< header name ("dgd_mgal")
  std::string unit;     ///< "s", "deg", "m", "mGal", "" for the line id
  std::string meaning;  ///< one sentence
};

/// The columns of gravity.csv in order (gravity_csv.hpp), with units and meaning.
[[nodiscard]] const std::vector<ProductColumn>& gravity_csv_columns();

/// One input of the product (report.json's "inputs" entries).
struct ProductInput {
  std::string role;    ///< imu, gnss, config, calibration, product (an adjusted product's source)
  std::string file;    ///< path as given
  std::string format;  ///< csv, sgb, imr, rtklib-pos, json
  std::string sha256;  ///< hex digest of the file
};

/// How the product was adjusted after processing (none for a `process` product).
struct ProductAdjustment {
  bool applied = false;  ///< false: the product of one flight as processed
  std::string method;    ///< "crossover adjustment" when applied
  std::string model;     ///< bias | bias-drift
  std::string datum;     ///< mean | FLIGHT/LINE held fixed
  std::string unit;      ///< line | flight: what one correction applies to
  std::string file;      ///< the adjustment document (adjustment.json)
};

/// The metadata of one product; std::nullopt / empty / NaN: unknown.
struct ProductMetadata {
  bool from_file = false;            ///< read from product.json (false: none was there)
  std::string software_name;         ///< "strapgrav"
  std::string software_version;      ///< "0.1.0"
  std::string filter_type;           ///< "gaussian-lowpass" or "none" (raw smoother output)
  double filter_length_s = kNaN;     ///< period passed at half amplitude
  double output_rate_hz = kNaN;      ///< rate of the rows
  std::string normal_gravity;        ///< the model's name (earth.hpp kNormalGravityModelName)
  std::string horizontal_datum;      ///< of lat_deg, lon_deg
  std::string height_datum;          ///< of h_m
  std::string time_base;             ///< of time_s
  std::optional<bool> drift_correction;  ///< closure drift removed linearly
  double drift_mgal_per_h = kNaN;    ///< the drift removed (or measured, when not applied)
  std::optional<ProductAdjustment> adjustment;  ///< after processing
  std::vector<ProductColumn> columns = gravity_csv_columns();  ///< gravity.csv's columns
  std::optional<std::vector<ProductInput>> inputs;  ///< with their SHA-256
};

/// The format tag and version of product.json.
inline constexpr const char* kProductFormat = "strapgrav-product";
/// The version of product.json this code writes and reads.
inline constexpr int kProductFormatVersion = 1;

/// The metadata's members that are unknown (their product.json keys), in document order.
[[nodiscard]] std::vector<std::string> unknown_metadata(const ProductMetadata& m);

/// product.json content (unknown members are null).
[[nodiscard]] nlohmann::json to_json(const ProductMetadata& m);

/**
 * @brief Parses product.json content.
 * @param j    the document
 * @param name how errors name it (the file)
 * @throws InputError naming `name` and the member for a wrong format tag, a
 *         version this code does not read, or a member of the wrong type
 */
[[nodiscard]] ProductMetadata product_metadata_from_json(const nlohmann::json& j, const std::string& name);

/// Writes DIR/product.json whole or not at all (atomic_file.hpp).
void write_product_metadata(const ProductMetadata& m, const std::string& dir);

/**
 * @brief DIR/product.json, or (no such file: a product older than
 *        product.json) metadata with every member unknown but the columns.
 * @throws InputError naming the file when it exists but is not valid
 */
[[nodiscard]] ProductMetadata read_product_metadata(const std::string& dir);

/**
 * @brief The metadata as "key: value" lines in a fixed order, for the text
 *        headers of the exports; unknown members read "unknown".
 */
[[nodiscard]] std::vector<std::string> metadata_text_lines(const ProductMetadata& m);

}  // namespace strapgrav
