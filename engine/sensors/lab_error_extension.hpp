/**
 * @file lab_error_extension.hpp
 * @brief Sensor error terms beyond ImuErrorSpec that make parametric
 *        (BSC/BSSC) calibration models fail: the quadratic response of each
 *        accelerometer. Simulated in the lab (engine/simulation/lab_simulation.hpp)
 *        and in flight (scenario key "lab_errors"), so that both can
 *        simulate the same sensor.
 */
#pragma once

#include <Eigen/Core>
#include <array>
#include <nlohmann/json.hpp>

#include "engine/formats/json_reader.hpp"

namespace strapgrav {

/**
 * @brief Lab-only sensor error terms beyond ImuErrorSpec: a quadratic
 *        response of each accelerometer,
 *
 *   δf_i = Σ_{j≤k} q_i,jk · f_j · f_k        (q in µg/g² in JSON),
 *
 * with the six products ordered (xx, yy, zz, xy, xz, yz). q_i,ii is the
 * second-order nonlinearity K2 and q_i,ij (j ≠ i) the cross-axis
 * nonlinearity K_ip/K_io of the IEEE accelerometer model (IEEE Std
 * 1293-2018, eq. 3); together they make the effective cross-coupling
 * ∂y_i/∂x_j depend on the pose, which no constant BSC/BSSC model represents.
 */
struct LabErrorExtension {
  /// q (SI: 1/(m/s²)) per sensor axis, products (xx, yy, zz, xy, xz, yz).
  std::array<std::array<double, 6>, 3> quadratic_per_mps2{};

  /// True when every coefficient is zero.
  [[nodiscard]] bool empty() const;
  /// The extra specific force δf for the true specific force f, m/s².
  [[nodiscard]] Eigen::Vector3d accel_error_mps2(const Eigen::Vector3d& f_mps2) const;
};

/// Parses {"quadratic_ug_per_g2": {"x": [6 values], "y": [..], "z": [..]}}
/// (µg/g², products xx, yy, zz, xy, xz, yz; axes not named: zero; strict,
/// calls o.finish()). @throws InputError naming the field path
[[nodiscard]] LabErrorExtension lab_error_extension_from_json(JsonObject& o);
/// The extension in the keys of lab_error_extension_from_json (round-trips).
[[nodiscard]] nlohmann::json to_json(const LabErrorExtension& e);

}  // namespace strapgrav
