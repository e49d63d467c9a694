/**
 * @file product_xyz.hpp
 * @brief The gravity product as Geosoft XYZ line data (DESIGN.md
 *        "Products"; `strapgrav export --format xyz`).
 *
 * ```
 * / strapgrav gravity product: Geosoft XYZ line data
 * / software: strapgrav 0.1.0
 * / …                                  (the metadata, product_metadata.hpp)
 * / column dgd_mgal [mGal]: …          (every column with unit and meaning)
 * / time_s lat_deg lon_deg h_m dgn_mgal dge_mgal dgd_mgal sdgn_mgal sdge_mgal sdgd_mgal
 * LINE L1
 * 312000.000000 50.030000000 10.030000000 2500.000 0.1234 -2.5000 12.0000 0.5000 0.5000 0.4000
 * …
 * TIE T1
 * …
 * ```
 * Geosoft's conventions: `/` starts a comment line, the last comment line
 * before the data names the columns, `LINE name` / `TIE name` starts a
 * section (a tie is a line whose id starts with T; a product whose ids are
 * all L-numbers has only LINE sections), values are separated by blanks and
 * `*` is the dummy (missing value, here the NaN of gravity.csv).
 * Rows off the lines (empty line id: turns, transits, parked periods) are
 * left out: Geosoft data outside a LINE/TIE section has no line to belong
 * to, and inventing one (e.g. "LINE 0") would make importers treat the
 * turns as a survey line; their count is given in the header.
 * Precision: degrees with 9 decimals (≈ 0.1 mm), heights 3, mGal 4 (as
 * gravity.csv), time 6.
 */
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "engine/formats/gravity_csv.hpp"
#include "engine/formats/product_metadata.hpp"

namespace strapgrav {

/// The columns of the XYZ data, in order (gravity.csv's without `line`).
[[nodiscard]] const std::vector<std::string>& xyz_columns();

/// The metadata as XYZ comment lines ("/ key: value", then "/ column NAME [unit]: meaning").
[[nodiscard]] std::string xyz_metadata_comments(const ProductMetadata& meta);
/// The comment lines that explain the sections and the dummy.
[[nodiscard]] std::string xyz_conventions_comments();
/// The comment line naming the columns (the last comment line before data).
[[nodiscard]] std::string xyz_column_names_comment();
/// The rows that no section holds (empty line id).
[[nodiscard]] std::size_t xyz_rows_off_lines(const std::vector<ProductRow>& rows);
/// Appends one LINE/TIE section per run of consecutive rows with one line id (rows off the lines left out).
void append_xyz_sections(std::string& out, const std::vector<ProductRow>& rows);

/**
 * @brief The XYZ text of the product: the metadata header, then one
 *        section per run of consecutive rows with one line id.
 * @param rows   gravity.csv's rows (time order)
 * @param meta   the product's metadata (unknown members say so)
 * @param flight the flight's name (the product directory), for the header
 */
[[nodiscard]] std::string product_xyz(const std::vector<ProductRow>& rows, const ProductMetadata& meta,
                                      const std::string& flight);

}  // namespace strapgrav
