/**
 * @file line_summary.hpp
 * @brief The survey lines of the product (lines.json): the detected lines
 *        (line_detection.hpp) on the product rows, each summarised by its
 *        ends, heading, length, height and the statistics of its product.
 */
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/formats/gravity_csv.hpp"
#include "engine/processing/line_detection.hpp"

namespace strapgrav {

/// Summary of one line (lines.json).
struct LineSummary {
  std::string id;                      ///< "L1", …
  double t_start_s, t_end_s;           ///< GPS s
  double lat0_deg, lon0_deg, lat1_deg, lon1_deg;  ///< start and end
  double heading_deg;                  ///< mean track
  double length_km;                    ///< along-track length
  double mean_h_m;                     ///< mean height
  Eigen::Vector3d mean_mgal, rms_mgal; ///< mean and RMS of the product
  Eigen::Vector3d mean_sigma_mgal;     ///< mean σ
};

/**
 * @brief Detects the lines on the track of the product rows and summarises
 *        each; the rows on a line get its id (ProductRow::line).
 * @param track  the velocity at each row (same indices as rows)
 * @param config the line detector's parameters
 * @param rows   the product rows (their `line` is set)
 */
[[nodiscard]] std::vector<LineSummary> summarize_lines(const std::vector<TrackSample>& track,
                                                       const LineDetectionConfig& config,
                                                       std::vector<ProductRow>& rows);

/// lines.json content: {"lines":[{"id", "t_start", "t_end", "start":{lat_deg, lon_deg},
/// "end":{…}, "heading_deg", "length_km", "mean_h_m", "mean_dg_mgal":{"n","e","d"},
/// "rms_dg_mgal":{…}, "mean_sigma_mgal":{…}}]}.
[[nodiscard]] nlohmann::json to_json(const std::vector<LineSummary>& lines);

}  // namespace strapgrav
