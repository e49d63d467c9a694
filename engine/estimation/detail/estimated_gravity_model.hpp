/**
 * @file estimated_gravity_model.hpp
 * @brief The gravity model the gravity filter's mechanization runs with: an
 *        internal of GravityFilter.
 */
#pragma once

#include <Eigen/Core>

#include "engine/earth/gravity_model.hpp"

namespace strapgrav {

namespace detail {
/// The mechanization's gravity: normal gravity (the cached expansion of
/// NormalGravityModel) plus the fed-back δĝ.
class EstimatedGravityModel final : public GravityModel {
 public:
  /// δĝ N, E, D, m/s².
  Eigen::Vector3d disturbance = Eigen::Vector3d::Zero();
  /// A known part of δg (the RTM effect of the terrain) added to γ, so that
  /// the δg state is the remainder; nullptr: none. Borrowed.
  const DisturbanceField* known = nullptr;
  /// γ(φ, h) + known(φ, λ, h) + δĝ in NED, m/s².
  [[nodiscard]] Eigen::Vector3d gravity_ned(double lat_rad, double lon_rad,
                                            double h_m) const override;

 private:
  NormalGravityModel normal_;
};
}  // namespace detail

}  // namespace strapgrav
