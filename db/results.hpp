/**
 * @file results.hpp
 * @brief Results of processing jobs: gravity product rows (bulk-loaded with
 *        COPY), closure and lines documents, report. A result set belongs to
 *        exactly one job and is written only inside JobQueue::complete().
 */
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/connection.hpp"

namespace strapgrav::db {

/// Columns of the gravity product, in DESIGN.md order.
inline const std::vector<std::string>& gravity_columns() {
  static const std::vector<std::string> c = {"time_s",    "lat_deg",   "lon_deg",  "h_m",
                                             "line",      "dgn_mgal",  "dge_mgal", "dgd_mgal",
                                             "sdgn_mgal", "sdge_mgal", "sdgd_mgal"};
  return c;
}

/// What a successful job produced (files as written by `strapgrav process`).
struct JobResults {
  std::filesystem::path gravity_csv;        ///< gravity.csv (DESIGN.md columns; extra columns ignored)
  std::optional<std::string> closure_json;  ///< closure.json text
  std::optional<std::string> lines_json;    ///< lines.json text
  std::optional<std::string> product_json;  ///< product.json text (the product's metadata)
  std::string report;                       ///< free-text report
  std::optional<std::string> report_html;   ///< report.html (the quality report), when written
};

/**
 * @brief Stores a result set for `job_id` on `c` (call inside the completion
 *        transaction). Throws DbError / std::runtime_error naming the file and
 *        line when gravity.csv is malformed.
 */
void store_results(Connection& c, std::int64_t job_id, std::int64_t flight_id,
                   const JobResults& r);

/// The job of the latest result set of a flight, if any.
std::optional<std::int64_t> latest_result_job(Connection& c, std::int64_t flight_id);

/// Streams the gravity rows of a job as CSV (header first) into `sink`; returns rows.
long gravity_csv(Connection& c, std::int64_t job_id,
                 const std::function<void(std::string_view)>& sink);

/**
 * @brief One page of the gravity rows of a job: rows with idx > after_idx,
 *        by idx, at most `limit`. Column 0 is idx, then gravity_columns()
 *        (text format; float8 in its shortest exact form). A result set is
 *        immutable once committed, so paging by idx (keyset) needs neither
 *        a transaction nor a connection between pages.
 */
Result gravity_page(Connection& c, std::int64_t job_id, long after_idx, int limit);

/// Number of gravity rows of a job.
long gravity_row_count(Connection& c, std::int64_t job_id);

/// The closure document of a job, if stored.
std::optional<std::string> closure_document(Connection& c, std::int64_t job_id);

/// The lines document of a job, if stored.
std::optional<std::string> lines_document(Connection& c, std::int64_t job_id);

/// The product metadata (product.json) of a job, if stored (result sets of
/// schema version 3 on).
std::optional<std::string> product_document(Connection& c, std::int64_t job_id);

/// The quality report (report.html) of a job, if stored (result sets of
/// schema version 4 on, processed with --report).
std::optional<std::string> report_html_document(Connection& c, std::int64_t job_id);

/**
 * @brief Per-flight closure summary of a campaign: the closure of the
 *        flight's latest successful job without a calibration, and of its
 *        latest successful job with one (any calibration document applies
 *        the sensor's thermal model: thermal, lut, bsc/bssc at temperature).
 */
struct ClosureRow {
  std::int64_t flight_id = 0;                    ///< flight
  std::string flight_name;                       ///< flight name
  std::string date;                              ///< YYYY-MM-DD
  int day_of_year = 0;                           ///< day of year of the flight date
  std::optional<std::string> plain_json;         ///< closure.json of the latest job without calibration
  std::optional<std::string> thermal_json;       ///< closure.json of the latest job with a calibration
  std::optional<std::int64_t> plain_job;         ///< that job (without calibration)
  std::optional<std::int64_t> thermal_job;       ///< that job (with calibration)
  std::optional<std::int64_t> calibration_id;    ///< the calibration it used
  std::optional<std::string> calibration_method; ///< its method (bsc|bssc|thermal|lut)
};

/// One row per flight of a campaign, by date.
std::vector<ClosureRow> campaign_closures(Connection& c, std::int64_t campaign_id);

}  // namespace strapgrav::db
