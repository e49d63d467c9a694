/**
 * @file gravity_csv.hpp
 * @brief The gravity product file of DESIGN.md, gravity.csv:
 *        time_s,lat_deg,lon_deg,h_m,line,dgn_mgal,dge_mgal,dgd_mgal,sdgn_mgal,sdge_mgal,sdgd_mgal
 *        (line empty off the survey lines; δg and σ NaN where the filter has
 *        no support). Column order is fixed by the header names.
 */
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace strapgrav {

/// One row of gravity.csv.
struct ProductRow {
  double time_s;             ///< GPS s
  double lat_deg, lon_deg;   ///< position
  double h_m;                ///< ellipsoidal height
  std::string line;          ///< line id, empty off the lines
  Eigen::Vector3d dg_mgal;   ///< δg N, E, D (filtered unless raw)
  Eigen::Vector3d sdg_mgal;  ///< 1-σ
};

/// Writes gravity.csv.
void write_gravity_csv(const std::vector<ProductRow>& rows, const std::string& path);
/// gravity.csv's header names, in order.
[[nodiscard]] const std::vector<std::string>& gravity_csv_header();
/**
 * @brief Appends one row as write_gravity_csv writes it (same digits: time
 *        shortest round trip, degrees 9 decimals, height 3, mGal 4; NaN
 *        empty), without the line break, so that a caller can add trailing
 *        columns (a campaign's flight) and stream rows without a file.
 */
void append_gravity_csv_row(std::string& out, const ProductRow& row);
/// Reads gravity.csv (as written by write_gravity_csv). @throws InputError with file:line
[[nodiscard]] std::vector<ProductRow> read_gravity_csv(const std::string& path);

}  // namespace strapgrav
