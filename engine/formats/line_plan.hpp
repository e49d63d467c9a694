/**
 * @file line_plan.hpp
 * @brief The crew's line plan (config `lines.plan`, issue 14): the planned
 *        survey lines and tie lines by name, in one of three forms found by
 *        content, not by the file name:
 *
 * | form | content |
 * |---|---|
 * | end points | CSV with the columns `name,lat1_deg,lon1_deg,lat2_deg,lon2_deg` (WGS84 degrees; either end may be flown first) |
 * | time windows | CSV with the columns `name,start_s,end_s` (the product's time base: the IMU file's) |
 * | GeoJSON | an RFC 7946 FeatureCollection of LineString features, each with a string property `"name"`; positions `[lon, lat(, h)]`, the first and last are the line's ends |
 *
 * Column order is free and extra columns are ignored (the CSV reader's
 * rules, csv.hpp). Names are 1–64 characters of letters, digits, `.`, `_`
 * and `-` (they become gravity.csv's `line` column and Geosoft XYZ section
 * names, where a comma or a blank would break the file), unique in the plan.
 * Every error is an InputError naming the file and the line (CSV) or the
 * feature (GeoJSON) and the field.
 */
#pragma once

#include <array>
#include <string>
#include <vector>

namespace strapgrav {

/// How a plan gives its lines.
enum class LinePlanForm {
  kEndPoints,    ///< CSV name,lat1_deg,lon1_deg,lat2_deg,lon2_deg
  kTimeWindows,  ///< CSV name,start_s,end_s
  kGeoJson,      ///< FeatureCollection of named LineStrings
};

/// One planned line.
struct PlannedLine {
  std::string name;                ///< the line's id in the products
  double lat1_deg = 0.0;           ///< first end (end-point forms)
  double lon1_deg = 0.0;           ///< first end
  double lat2_deg = 0.0;           ///< second end
  double lon2_deg = 0.0;           ///< second end
  /// Every vertex [lat_deg, lon_deg] in order (GeoJSON; the two ends for the CSV form).
  std::vector<std::array<double, 2>> vertices_deg;
  double start_s = 0.0;            ///< window start (time-window form), product time base
  double end_s = 0.0;              ///< window end
  std::string where;               ///< "plan.csv:4", "plan.geojson: features[2]" (for messages)
};

/// A parsed line plan.
struct LinePlan {
  std::string path;                ///< the file it was read from
  LinePlanForm form = LinePlanForm::kEndPoints;  ///< its form
  std::vector<PlannedLine> lines;  ///< in the file's order
  /// True for the time-window form (no geometry).
  [[nodiscard]] bool has_time_windows() const { return form == LinePlanForm::kTimeWindows; }
};

/// The form's name for messages and reports ("end points", "time windows", "GeoJSON").
[[nodiscard]] const char* line_plan_form_name(LinePlanForm form);

/**
 * @brief Reads a line plan, its form found by content (a `{` first: GeoJSON;
 *        else the CSV header's columns).
 * @throws InputError naming the file, line/feature and field: not a plan,
 *         a bad or duplicate name, a coordinate out of range, ends that
 *         coincide, a window that ends before it starts or overlaps another,
 *         an empty plan
 */
[[nodiscard]] LinePlan read_line_plan(const std::string& path);

/// Writes an end-point plan (name,lat1_deg,lon1_deg,lat2_deg,lon2_deg) at full precision.
void write_line_plan_csv(const std::vector<PlannedLine>& lines, const std::string& path);

}  // namespace strapgrav
