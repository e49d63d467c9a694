#include "engine/formats/product_geojson.hpp"

#include <cmath>

#include "engine/core/units.hpp"
#include "engine/earth/earth.hpp"

namespace strapgrav {

namespace {

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json ned(const Eigen::Vector3d& v) {
  return {{"n", number_or_null(v.x())}, {"e", number_or_null(v.y())}, {"d", number_or_null(v.z())}};
}

/// lines.json's statistics of rows[first..last] computed from the rows
/// (line_summary.cpp's definitions; each mean over the rows where that
/// component has a value).
nlohmann::json statistics_from_rows(const std::vector<ProductRow>& rows, std::size_t first, std::size_t last) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero(), ssum = Eigen::Vector3d::Zero();
  Eigen::Vector3d n = Eigen::Vector3d::Zero(), ns = Eigen::Vector3d::Zero();
  double h_sum = 0.0, length_m = 0.0;
  std::size_t nh = 0;
  for (std::size_t i = first; i <= last; ++i) {
    const ProductRow& r = rows[i];
    for (int k = 0; k < 3; ++k) {
      if (std::isfinite(r.dg_mgal[k])) sum[k] += r.dg_mgal[k], sum2[k] += r.dg_mgal[k] * r.dg_mgal[k], n[k] += 1;
      if (std::isfinite(r.sdg_mgal[k])) ssum[k] += r.sdg_mgal[k], ns[k] += 1;
    }
    if (std::isfinite(r.h_m)) h_sum += r.h_m, ++nh;
    if (i > first) {
      // The horizontal distance as the processing measures a line's length.
      const earth::Geodetic a{rows[i - 1].lat_deg * kDeg_rad, rows[i - 1].lon_deg * kDeg_rad, 0.0};
      const earth::Geodetic b{r.lat_deg * kDeg_rad, r.lon_deg * kDeg_rad, 0.0};
      const double d = earth::ned_offset(a, b).head<2>().norm();
      if (std::isfinite(d)) length_m += d;
    }
  }
  const ProductRow& a = rows[first];
  const ProductRow& b = rows[last];
  return {{"id", a.line},
          {"t_start", a.time_s},
          {"t_end", b.time_s},
          {"start", {{"lat_deg", a.lat_deg}, {"lon_deg", a.lon_deg}}},
          {"end", {{"lat_deg", b.lat_deg}, {"lon_deg", b.lon_deg}}},
          {"length_km", length_m / 1000.0},
          {"mean_h_m", nh ? nlohmann::json(h_sum / static_cast<double>(nh)) : nlohmann::json(nullptr)},
          {"mean_dg_mgal", ned(sum.cwiseQuotient(n))},
          {"rms_dg_mgal", ned(sum2.cwiseQuotient(n).cwiseSqrt())},
          {"mean_sigma_mgal", ned(ssum.cwiseQuotient(ns))},
          {"samples", last - first + 1}};
}

/// lines.json's entry of line `id`, or null.
const nlohmann::json* lines_json_entry(const nlohmann::json& lines_json, const std::string& id) {
  if (!lines_json.is_object() || !lines_json.contains("lines") || !lines_json.at("lines").is_array()) return nullptr;
  for (const nlohmann::json& l : lines_json.at("lines"))
    if (l.is_object() && l.contains("id") && l.at("id") == id) return &l;
  return nullptr;
}

nlohmann::json line_feature(const std::vector<ProductRow>& rows, std::size_t first, std::size_t last,
                            const std::string& flight, const nlohmann::json& lines_json) {
  nlohmann::json coords = nlohmann::json::array(), times = nlohmann::json::array(), dgd = nlohmann::json::array();
  for (std::size_t i = first; i <= last; ++i) {
    const ProductRow& r = rows[i];
    if (!std::isfinite(r.lat_deg) || !std::isfinite(r.lon_deg) || !std::isfinite(r.h_m)) continue;
    coords.push_back({r.lon_deg, r.lat_deg, r.h_m});
    times.push_back(r.time_s);
    dgd.push_back(number_or_null(r.dg_mgal.z()));
  }
  const std::string& id = rows[first].line;
  const nlohmann::json* entry = lines_json_entry(lines_json, id);
  nlohmann::json geometry = nullptr;
  if (coords.size() >= 2) geometry = {{"type", "LineString"}, {"coordinates", coords}};
  return {{"type", "Feature"},
          {"geometry", geometry},
          {"properties",
           {{"line", id},
            {"kind", id.front() == 'T' ? "tie" : "line"},
            {"flight", flight},
            {"statistics", entry ? *entry : statistics_from_rows(rows, first, last)},
            {"statistics_source", entry ? "lines.json" : "gravity.csv"},
            {"time_s", times},
            {"dgd_mgal", dgd}}}};
}

}  // namespace

nlohmann::json product_geojson(const std::vector<ProductRow>& rows, const ProductMetadata& meta,
                               const std::string& flight, const nlohmann::json& lines_json) {
  nlohmann::json features = nlohmann::json::array();
  for (std::size_t i = 0; i < rows.size();) {
    if (rows[i].line.empty()) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < rows.size() && rows[j + 1].line == rows[i].line) ++j;
    features.push_back(line_feature(rows, i, j, flight, lines_json));
    i = j + 1;
  }
  nlohmann::json metadata = to_json(meta);
  metadata["flight"] = flight;
  metadata["metadata_source"] = meta.from_file ? nlohmann::json("product.json") : nlohmann::json(nullptr);
  metadata["unknown_metadata"] = unknown_metadata(meta);
  return {{"type", "FeatureCollection"}, {"strapgrav", metadata}, {"features", features}};
}

}  // namespace strapgrav
