/**
 * @file campaign_closure.hpp
 * @brief The campaign closure table: per flight the day of year, the sensor
 *        temperature range, the duration and the error of closure and drift
 *        without and with each calibration; mean/min/max/σ/RMS rows; text
 *        and JSON renderings (layout of the Chile 2013 table, METHODS.md
 *        "Reference campaigns").
 *
 * Per flight and variant (no correction, or one calibration document
 * applied to every IMU sample before mechanization) the flight is processed
 * (process_flight) and its Closure taken: error of closure = post-flight
 * minus pre-flight estimate of δg_D at the parking position, each relative to
 * its reference; drift = closure / duration (DESIGN.md, closure.json).
 *
 * Columns: the sensor temperature min/max over the flight and the duration
 * (time between the mid-times of the two static periods, the one the drift
 * is divided by) are taken from the uncorrected run (they do not depend on
 * the correction). The day of year is the UTC day of the first GNSS fix
 * (the GNSS time is GPS time, converted with the GPS−UTC leap seconds,
 * gps_to_utc_date()).
 *
 * Summary rows over the flights whose closure is valid, per column:
 * mean, min, max, σ (sample standard deviation, n − 1 in the denominator;
 * the Chile figures, mean 20.0, σ 9.3, RMS 22.0 over 17 flights, agree
 * with it, and with n, within their rounding) and RMS = √(Σx²/n).
 */
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/formats/gps_time.hpp"
#include "engine/calibration/calibration.hpp"
#include "engine/processing/flight_data.hpp"
#include "engine/processing/closure.hpp"
#include "engine/processing/processing_config.hpp"

namespace strapgrav {

/// One flight's error of closure under one variant.
struct ClosureCell {
  bool valid = false;               ///< both static periods and references found
  double closure_mgal = kNaN;       ///< post − pre, mGal
  double drift_mgal_per_h = kNaN;   ///< closure / duration, mGal/h
  std::string note;                 ///< why not valid
};

/// One row of the table.
struct CampaignFlightRow {
  std::string name;                 ///< flight name (e.g. its directory)
  int day_of_year = 0;              ///< UTC day of year of the first GNSS fix
  double temp_min_c = kNaN;         ///< lowest sensor temperature in flight, °C
  double temp_max_c = kNaN;         ///< highest sensor temperature in flight, °C
  double duration_h = kNaN;         ///< between the mid-times of the static periods, h
  std::vector<ClosureCell> cells;   ///< one per variant of the table
};

/// The table: variants (columns) and flights (rows).
struct CampaignClosureTable {
  std::vector<std::string> variants{"none"};  ///< column names; [0] = no correction
  std::vector<CampaignFlightRow> flights;      ///< rows in input order
};

/// Statistics of one column over the valid flights.
struct ColumnStatistics {
  int count = 0;       ///< values
  double mean = kNaN;  ///< mean
  double min = kNaN;   ///< minimum
  double max = kNaN;   ///< maximum
  double sigma = kNaN; ///< sample standard deviation (n − 1; NaN for n < 2)
  double rms = kNaN;   ///< √(Σx²/n)
};

/// Statistics of the values (NaN entries are skipped).
[[nodiscard]] ColumnStatistics column_statistics(const std::vector<double>& values);

/// The summary rows of the table.
struct CampaignSummary {
  ColumnStatistics temp_min_c;                 ///< sensor temperature minimum
  ColumnStatistics temp_max_c;                 ///< sensor temperature maximum
  ColumnStatistics duration_h;                 ///< duration
  std::vector<ColumnStatistics> closure_mgal;  ///< per variant
  std::vector<ColumnStatistics> drift_mgal_per_h;  ///< per variant
};

/// Summary over the flights whose uncorrected closure is valid (closure
/// and drift columns: over each variant's valid cells).
[[nodiscard]] CampaignSummary summarize(const CampaignClosureTable& t);

/// One column of the table: a name and, for a calibration, the document.
struct CampaignVariant {
  std::string name;                                        ///< column name
  std::shared_ptr<const CalibrationDocument> calibration;  ///< nullptr: no correction
};

/// The column name of a calibration: "bsc", "bssc", "thermal-bsc",
/// "thermal-bssc", "thermal-zbias", "lut-TRP", …
[[nodiscard]] std::string variant_name(const CalibrationDocument& d);

/**
 * @brief Processes one flight once per variant and returns its row.
 * @param name   flight name
 * @param data   the flight's recordings (load_flight_data)
 * @param config processing config (with the reference gravity of its parking position)
 * @param variants the columns; variants[0] should be the uncorrected one
 * @param progress (may be empty) fraction of this flight done
 * @throws InputError from the processing
 */
[[nodiscard]] CampaignFlightRow process_campaign_flight(const std::string& name, const FlightData& data,
                                                        const ProcessingConfig& config,
                                                        const std::vector<CampaignVariant>& variants,
                                                        const std::function<void(double)>& progress = {});

/// A row from already computed closures (one per variant, [0] uncorrected).
[[nodiscard]] CampaignFlightRow campaign_row(const std::string& name, int day_of_year,
                                             const std::vector<Closure>& closures);

/// The text table (fixed-width columns, durations as h:mm, summary rows).
[[nodiscard]] std::string format_campaign_table(const CampaignClosureTable& t);

/// The table as JSON: {"variants", "flights": [...], "summary": {...}}.
[[nodiscard]] nlohmann::json to_json(const CampaignClosureTable& t);

}  // namespace strapgrav
