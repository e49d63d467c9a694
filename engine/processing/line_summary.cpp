#include "engine/processing/line_summary.hpp"

#include "engine/processing/detail/horizontal_distance.hpp"

namespace strapgrav {

std::vector<LineSummary> summarize_lines(const std::vector<TrackSample>& track, const LineDetectionConfig& detection,
                                         const LinePlanConfig& plan, std::vector<ProductRow>& rows,
                                         LinePlanOutcome* outcome) {
  std::vector<TrackPosition> positions;
  positions.reserve(rows.size());
  for (const ProductRow& r : rows) positions.push_back({r.lat_deg, r.lon_deg, r.h_m});
  std::vector<DetectedLine> found;
  if (plan.enabled()) {
    PlanMatch m = match_line_plan(plan, track, positions, detection);
    found = std::move(m.lines);
    if (outcome != nullptr)
      *outcome = {true, plan.path, line_plan_form_name(plan.plan.form), plan.plan.lines.size(), std::move(m.not_flown)};
  } else {
    found = classify_lines(detect_lines(track, detection), track, positions, detection);
    if (outcome != nullptr) *outcome = {};
  }
  std::vector<LineSummary> lines;
  for (const DetectedLine& l : found) {
    LineSummary s;
    s.id = l.id;
    s.source = plan.enabled() ? "plan" : "detected";
    s.coverage = l.coverage;
    s.heading_deg = l.track_deg;
    const ProductRow& a = rows[l.first];
    const ProductRow& b = rows[l.last];
    s.t_start_s = a.time_s;
    s.t_end_s = b.time_s;
    s.lat0_deg = a.lat_deg;
    s.lon0_deg = a.lon_deg;
    s.lat1_deg = b.lat_deg;
    s.lon1_deg = b.lon_deg;
    s.length_km = 0;
    s.mean_h_m = 0;
    s.mean_mgal.setZero();
    s.rms_mgal.setZero();
    s.mean_sigma_mgal.setZero();
    const double n = static_cast<double>(l.last - l.first + 1);
    for (std::size_t i = l.first; i <= l.last; ++i) {
      ProductRow& r = rows[i];
      r.line = l.id;
      s.mean_h_m += r.h_m / n;
      s.mean_mgal += r.dg_mgal / n;
      s.rms_mgal += r.dg_mgal.cwiseAbs2() / n;
      s.mean_sigma_mgal += r.sdg_mgal / n;
      if (i > l.first)
        s.length_km +=
            detail::horizontal_distance_m(rows[i - 1].lat_deg, rows[i - 1].lon_deg, r.lat_deg, r.lon_deg) / 1000.0;
    }
    s.rms_mgal = s.rms_mgal.cwiseSqrt();
    lines.push_back(s);
  }
  return lines;
}

nlohmann::json to_json(const std::vector<LineSummary>& lines, const LinePlanOutcome& plan) {
  nlohmann::json a = nlohmann::json::array();
  for (const LineSummary& l : lines) {
    // Labelled components (issue 12): {"n":…,"e":…,"d":…}, not a bare array
    // whose order a reader must know.
    auto v3 = [](const Eigen::Vector3d& v) { return nlohmann::json{{"n", v.x()}, {"e", v.y()}, {"d", v.z()}}; };
    nlohmann::json e{{"id", l.id},
                 {"source", l.source},
                 {"t_start", l.t_start_s},
                 {"t_end", l.t_end_s},
                 {"start", {{"lat_deg", l.lat0_deg}, {"lon_deg", l.lon0_deg}}},
                 {"end", {{"lat_deg", l.lat1_deg}, {"lon_deg", l.lon1_deg}}},
                 {"heading_deg", l.heading_deg},
                 {"length_km", l.length_km},
                 {"mean_h_m", l.mean_h_m},
                 {"mean_dg_mgal", v3(l.mean_mgal)},
                 {"rms_dg_mgal", v3(l.rms_mgal)},
                 {"mean_sigma_mgal", v3(l.mean_sigma_mgal)}};
    if (l.coverage >= 0.0) e["coverage"] = l.coverage;
    a.push_back(std::move(e));
  }
  nlohmann::json j{{"lines", a}};
  if (plan.used)
    j["plan"] = {{"path", plan.path}, {"form", plan.form}, {"planned", plan.planned}, {"not_flown", plan.not_flown}};
  return j;
}

}  // namespace strapgrav
