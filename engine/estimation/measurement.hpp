/**
 * @file measurement.hpp
 * @brief The measurements of the gravity filter: their kinds (the bits of
 *        FilterEpoch::measurements) and the record of one the χ² gate
 *        rejected.
 */
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace strapgrav {

/// Kind of a measurement.
enum class MeasurementKind : std::uint8_t {
  kPosition = 1,      ///< GNSS antenna position
  kVelocity = 2,      ///< GNSS antenna velocity
  kZeroVelocity = 4,  ///< ZUPT
  kZeroRate = 8,      ///< zero angular rate w.r.t. the Earth (ZARU)
  kGravityReference = 16,  ///< known gravity disturbance at a parking position
};

/**
 * @brief One GNSS position update as the gate saw it, accepted or not: the
 *        compact per-fix record the quality report plots (innovations vs
 *        time with the rejected fixes marked). 24 bytes a fix, so a 5-h
 *        flight at 10 Hz keeps < 5 MB; the forward pass only appends.
 */
struct InnovationRecord {
  double time_s = 0.0;       ///< epoch, GPS s
  float norm_m = 0.0F;       ///< |ν| of the antenna position, m
  float chi2 = 0.0F;         ///< its νᵀS⁻¹ν
  bool accepted = true;      ///< passed the gate (or applied by the gate recovery)
};

/// A measurement the χ² gate rejected.
struct RejectedMeasurement {
  double time_s = 0.0;                                    ///< epoch
  MeasurementKind kind = MeasurementKind::kPosition;      ///< which one
  double chi2 = 0.0;                                      ///< its νᵀS⁻¹ν
  Eigen::Vector3d innovation = Eigen::Vector3d::Zero();   ///< ν (m, m/s or rad/s)
};

}  // namespace strapgrav
