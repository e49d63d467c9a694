// JSON helpers of the calibration documents (see document_json.hpp).
#include "engine/calibration/detail/document_json.hpp"

#include <cmath>

#include "engine/core/types.hpp"

namespace strapgrav::detail {

nlohmann::json num_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

double number_or_null(JsonObject& o, const std::string& key) {
  const nlohmann::json* v = o.raw(key);
  if (v == nullptr || v->is_null()) return kNaN;
  if (!v->is_number()) o.fail(key, "expected a number or null");
  return v->get<double>();
}

double required_number_or_null(JsonObject& o, const std::string& key) {
  const nlohmann::json* v = o.raw(key);
  if (v == nullptr) o.fail(key, "missing required field");
  if (v->is_null()) return kNaN;
  if (!v->is_number()) o.fail(key, "expected a number or null");
  return v->get<double>();
}

Eigen::Vector3d vec3(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

}  // namespace strapgrav::detail
