/**
 * @file gravity_model.hpp
 * @brief The pluggable gravity model of the mechanization: normal gravity, or
 *        normal gravity plus a disturbance field.
 */
#pragma once

#include <Eigen/Core>

#include "engine/earth/earth.hpp"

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

/**
 * @brief WGS84 normal gravity γ (GeographicLib::NormalGravity) with a local
 *        quadratic expansion in (Δφ, Δh) for speed.
 *
 * The mechanization asks for gravity at every IMU epoch; the closed form
 * costs ~180 ns. Around an expansion point refreshed whenever the query moves
 * more than kBoxLat_rad in latitude or kBoxH_m in height, the model uses the
 * full second-order Taylor polynomial (value, gradient and Hessian in φ and h,
 * from a 3×3 stencil of exact evaluations). The neglected third-order terms
 * are below 1e-11 m/s² (1e-6 mGal) inside the box (test_gravity_model).
 * Keeps mutable state: use one instance per thread.
 */
class NormalGravityModel final : public GravityModel {
 public:
  /// Half-width of the expansion box in latitude (≈ 640 m).
  static constexpr double kBoxLat_rad = 1e-4;
  /// Half-width of the expansion box in height.
  static constexpr double kBoxH_m = 100.0;

  [[nodiscard]] Eigen::Vector3d gravity_ned(double lat_rad, double /*lon_rad*/,
                                            double h_m) const override;

 private:
  mutable bool valid_ = false;
  mutable double lat0_ = 0.0, h0_ = 0.0;
  // Taylor coefficients of the north and down components:
  // g = c0 + c_lat·x + c_h·y + ½c_ll·x² + c_lh·x·y + ½c_hh·y², x = Δφ/box, y = Δh/box.
  mutable Eigen::Vector2d c0_, c_lat_, c_h_, c_ll_, c_lh_, c_hh_;
  void expand(double lat_rad, double h_m) const;
};

/// Normal gravity plus a disturbance field: g = γ + δg. Does not own the field.
class DisturbedGravityModel final : public GravityModel {
 public:
  /// @param field the disturbance; must outlive this model.
  explicit DisturbedGravityModel(const DisturbanceField& field) : field_(field) {}
  [[nodiscard]] Eigen::Vector3d gravity_ned(double lat_rad, double lon_rad,
                                            double h_m) const override {
    return normal_.gravity_ned(lat_rad, lon_rad, h_m) + field_.disturbance_ned(lat_rad, lon_rad, h_m);
  }

 private:
  const DisturbanceField& field_;
  NormalGravityModel normal_;
};

}  // namespace strapgrav
