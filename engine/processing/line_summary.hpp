/**
 * @file line_summary.hpp
 * @brief The survey lines of the product (lines.json): the lines along the
 *        crew's plan (line_plan_matching.hpp) or, without one, the survey
 *        lines among the straight and level legs (line_classification.hpp),
 *        on the product rows, each summarised by its ends, heading, length,
 *        height and the statistics of its product.
 */
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/formats/gravity_csv.hpp"
#include "engine/processing/line_detection.hpp"
#include "engine/processing/line_plan_matching.hpp"

namespace strapgrav {

/// Summary of one line (lines.json).
struct LineSummary {
  std::string id;                      ///< "L101", "T1", "L103.2" or the plan's name
  double t_start_s, t_end_s;           ///< GPS s
  double lat0_deg, lon0_deg, lat1_deg, lon1_deg;  ///< start and end
  double heading_deg;                  ///< mean track
  double length_km;                    ///< along-track length
  double mean_h_m;                     ///< mean height
  Eigen::Vector3d mean_mgal, rms_mgal; ///< mean and RMS of the product
  Eigen::Vector3d mean_sigma_mgal;     ///< mean σ
  std::string source = "detected";     ///< "plan" (the crew's plan) or "detected" (no plan)
  double coverage = -1.0;              ///< with a plan: fraction of the planned line flown; −1 without
};

/// What became of a line plan (lines.json "plan", report.json "line_plan").
struct LinePlanOutcome {
  bool used = false;                   ///< a plan was given
  std::string path;                    ///< its file
  std::string form;                    ///< line_plan_form_name
  std::size_t planned = 0;             ///< lines in the plan
  std::vector<std::string> not_flown;  ///< planned lines without a pass
};

/**
 * @brief Finds the lines on the track of the product rows and summarises
 *        each; the rows on a line get its id (ProductRow::line).
 * @param track     the velocity at each row (same indices as rows)
 * @param detection the line detector's and classification's parameters
 * @param plan      the crew's plan (used when enabled())
 * @param rows      the product rows (their `line` is set)
 * @param outcome   receives what became of the plan (may be null)
 */
[[nodiscard]] std::vector<LineSummary> summarize_lines(const std::vector<TrackSample>& track,
                                                       const LineDetectionConfig& detection,
                                                       const LinePlanConfig& plan, std::vector<ProductRow>& rows,
                                                       LinePlanOutcome* outcome = nullptr);

/// lines.json content: {"lines":[{"id", "source", ["coverage",] "t_start", "t_end",
/// "start":{lat_deg, lon_deg}, "end":{…}, "heading_deg", "length_km", "mean_h_m",
/// "mean_dg_mgal":{"n","e","d"}, "rms_dg_mgal":{…}, "mean_sigma_mgal":{…}}]
/// [, "plan":{"path", "form", "planned", "not_flown":[names]}]}; "plan" only with a plan.
[[nodiscard]] nlohmann::json to_json(const std::vector<LineSummary>& lines, const LinePlanOutcome& plan = {});

}  // namespace strapgrav
