/**
 * @file held_bias_variance.hpp
 * @brief The variance the held vertical product (gravity_product.hpp
 *        hold_vertical_bias) adds to the smoother's σ: the change of the
 *        vertical accelerometer bias since the pre-flight period, which no
 *        in-flight measurement separates from δg_D (METHODS.md, system
 *        analysis). Two parts:
 *
 * - the filter's random-walk bias model, PSD q_b (imu.accel_bias_rw):
 *   q_b·(t − t₀) after the pre-flight mid-time t₀, or the Brownian bridge
 *   q_b·(t − t₀)(t₁ − t)/(t₁ − t₀) when the linear drift correction ties the
 *   bias to the post-flight period at t₁ too;
 * - the thermal drift the profile documents (imu_error_spec.hpp, "accel bias
 *   vs T"; on the navigation-grade z accelerometer 1.5 µg/°C + 0.02 µg/°C²):
 *   with the recorded sensor temperature T(t), the bias moves by
 *   ΔP(t) = P_z(T(t)) − P_z(T₀) since the pre-flight period. That is a
 *   deterministic function of the temperature, not a random walk: its
 *   1-σ is r·|ΔP(t)| (r = imu.accel_thermal_residual: 1 uncalibrated, the
 *   reference campaign's residual after a thermal calibration otherwise),
 *   and with the drift correction r·|ΔP(t) − ΔP(t₁)(t − t₀)/(t₁ − t₀)|,
 *   what a linear removal leaves of it. Without it an uncalibrated 6-h
 *   flight states σ_D ≈ 1 mGal beside a 15-mGal error (issue 13, defect 9).
 *   When a thermal calibration states its own uncertainty
 *   (imu.accel_z_thermal_calibration, thermal_calibration_variance.hpp),
 *   that replaces the fraction r, plus the profile's whole drift beyond
 *   the calibrated range (where the correction is held at the range's end).
 *
 * The 120-s low-pass reduces neither: both vary over hours.
 */
#pragma once

#include <vector>

#include "engine/core/time_interval.hpp"
#include "engine/processing/processing_config.hpp"
#include "engine/processing/smoothed_epoch.hpp"

namespace strapgrav {

/**
 * @brief 1-σ of the unseen vertical bias change at each time, m/s².
 * @param epochs        smoothed epochs in time order (positions, temperatures)
 * @param times_s       where it is wanted (time order not required)
 * @param statics       parked periods (the first and last are t₀ and t₁)
 * @param imu           the filter's IMU model (q_b, thermal model, residual)
 * @param bridge        the linear drift correction ties the bias to t₁ too
 */
[[nodiscard]] std::vector<double> held_bias_sigma_mps2(const std::vector<SmoothedEpoch>& epochs,
                                                       const std::vector<double>& times_s,
                                                       const std::vector<TimeInterval>& statics,
                                                       const FilterImuModel& imu, bool bridge);

}  // namespace strapgrav
