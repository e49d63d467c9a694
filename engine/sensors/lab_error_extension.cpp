// Quadratic accelerometer response (see lab_error_extension.hpp).
#include "engine/sensors/lab_error_extension.hpp"

#include "engine/core/units.hpp"
#include "engine/sensors/detail/axis_names.hpp"

namespace strapgrav {

namespace {

/// Order of the six quadratic products (xx, yy, zz, xy, xz, yz).
constexpr int kQuadPairs[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};

}  // namespace

using detail::kAxisNames;

LabErrorExtension lab_error_extension_from_json(JsonObject& g) {
  LabErrorExtension e;
  if (g.has("quadratic_ug_per_g2")) {
    JsonObject q = g.object("quadratic_ug_per_g2");
    for (std::size_t i = 0; i < 3; ++i) {
      if (!q.has(kAxisNames[i])) continue;
      const std::vector<double> v = q.numbers(kAxisNames[i], 6);
      for (std::size_t p = 0; p < 6; ++p)
        e.quadratic_per_mps2[i][p] = v[p] * kMicroG_mps2 / (kG0_mps2 * kG0_mps2);
    }
    q.finish();
  }
  g.finish();
  return e;
}

nlohmann::json to_json(const LabErrorExtension& e) {
  nlohmann::json quad = nlohmann::json::object();
  for (std::size_t i = 0; i < 3; ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (double q : e.quadratic_per_mps2[i]) row.push_back(q * kG0_mps2 * kG0_mps2 / kMicroG_mps2);
    quad[kAxisNames[i]] = row;
  }
  return {{"quadratic_ug_per_g2", quad}};
}

bool LabErrorExtension::empty() const {
  for (const auto& row : quadratic_per_mps2)
    for (double q : row)
      if (q != 0.0) return false;
  return true;
}

Eigen::Vector3d LabErrorExtension::accel_error_mps2(const Eigen::Vector3d& f) const {
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) {
    const auto& q = quadratic_per_mps2[static_cast<std::size_t>(i)];
    double acc = 0.0;
    for (std::size_t p = 0; p < 6; ++p) acc += q[p] * f[kQuadPairs[p][0]] * f[kQuadPairs[p][1]];
    e[i] = acc;
  }
  return e;
}

}  // namespace strapgrav
