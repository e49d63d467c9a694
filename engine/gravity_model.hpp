/**
 * @file gravity_model.hpp
 * @brief The pluggable gravity model of the mechanization: normal gravity, or
 *        normal gravity plus a disturbance field.
 */
#pragma once

#include <Eigen/Core>

#include "engine/earth.hpp"

namespace strapgrav {

/**
 * @brief A gravity disturbance field δg = g − γ, NED components, m/s².
 */
class DisturbanceField {
 public:
  virtual ~DisturbanceField() = default;
  /// δg in NED at the point, m/s².
  [[nodiscard]] virtual Eigen::Vector3d disturbance_ned(double lat_rad, double lon_rad,
                                                        double h_m) const = 0;
};

/**
 * @brief Gravity (gravitation plus centrifugal) in NED as the mechanization
 *        sees it.
 */
class GravityModel {
 public:
  virtual ~GravityModel() = default;
  /// Gravity vector g in NED at the point, m/s² (down component ≈ +9.8).
  [[nodiscard]] virtual Eigen::Vector3d gravity_ned(double lat_rad, double lon_rad,
                                                    double h_m) const = 0;
};

/// WGS84 normal gravity γ only.
class NormalGravityModel final : public GravityModel {
 public:
  [[nodiscard]] Eigen::Vector3d gravity_ned(double lat_rad, double /*lon_rad*/,
                                            double h_m) const override {
    return earth::normal_gravity_ned(lat_rad, h_m);
  }
};

/// Normal gravity plus a disturbance field: g = γ + δg. Does not own the field.
class DisturbedGravityModel final : public GravityModel {
 public:
  /// @param field the disturbance; must outlive this model.
  explicit DisturbedGravityModel(const DisturbanceField& field) : field_(field) {}
  [[nodiscard]] Eigen::Vector3d gravity_ned(double lat_rad, double lon_rad,
                                            double h_m) const override {
    return earth::normal_gravity_ned(lat_rad, h_m) + field_.disturbance_ned(lat_rad, lon_rad, h_m);
  }

 private:
  const DisturbanceField& field_;
};

}  // namespace strapgrav
