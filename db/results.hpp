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
  std::string report;                       ///< free-text report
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

/// Number of gravity rows of a job.
long gravity_row_count(Connection& c, std::int64_t job_id);

/// The closure document of a job, if stored.
std::optional<std::string> closure_document(Connection& c, std::int64_t job_id);

/// The lines document of a job, if stored.
std::optional<std::string> lines_document(Connection& c, std::int64_t job_id);

/// Per-flight closure summary of a campaign (latest results without/with thermal correction).
struct ClosureRow {
  std::int64_t flight_id = 0;                ///< flight
  std::string flight_name;                   ///< flight name
  std::string date;                          ///< YYYY-MM-DD
  int day_of_year = 0;                       ///< day of year of the flight date
  std::optional<std::string> plain_json;     ///< closure.json of the latest job without thermal calibration
  std::optional<std::string> thermal_json;   ///< closure.json of the latest job with a thermal calibration
};

/// One row per flight of a campaign, by date.
std::vector<ClosureRow> campaign_closures(Connection& c, std::int64_t campaign_id);

}  // namespace strapgrav::db
