/**
 * @file thermal_calibration_variance.hpp
 * @brief What a thermal calibration leaves of the z accelerometer's thermal
 *        drift, from the calibration's own statistics: the σ of its z bias
 *        polynomial's coefficients (thermal_fit.hpp: from the residual
 *        scatter of the per-temperature, per-repetition fits, so lab noise,
 *        in-run wander during the session and whatever the polynomial does
 *        not model all show in it), propagated to the change of the bias
 *        between the pre-flight temperature T₀ and the temperature T(t):
 *
 *   δ(t) = Σ_{k≥1} δc_k·d_k(t),   d_k(t) = (T(t) − T_r)^k − (T₀ − T_r)^k,
 *   σ²(t) = Σ_{k≥1} σ(c_k)²·(d_k(t) − u·d_k(t₁))²,
 *
 * with u = (t − t₀)/(t₁ − t₀) when the linear drift correction ties the
 * product to the post-flight temperature T(t₁) too (u = 0 without it). The
 * coefficients are taken independent: the fit's reference T_r is the middle
 * of the calibrated range, where the odd and even powers hardly correlate;
 * c₀ cancels. Temperatures are clamped into the calibrated range, as the
 * correction is (calibration_thermal.hpp).
 *
 * Why not the fixed fraction of the profile's drift (processing_config.hpp,
 * kThermalCalibrationResidual: the Chile closures, 1.74 of 22 mGal): that
 * figure holds the reference campaign's in-run wander too (the random walk
 * of held_bias_variance.hpp carries it already) and says nothing of the
 * calibration at hand; on the 4-h cabin flights of issue 16 it states
 * σ_D 1.79 mGal beside an error of 0.81 (tests/unit/processing/
 * test_thermal_acceptance.cpp).
 */
#pragma once

#include "engine/calibration/calibration.hpp"
#include "engine/processing/processing_config.hpp"

namespace strapgrav {

/// The z bias curve's uncertainty of a thermal calibration document (BSC,
/// BSSC or 1-D zbias model); empty for any other document.
[[nodiscard]] ThermalBiasUncertainty thermal_calibration_uncertainty(const CalibrationDocument& doc);

/**
 * @brief 1-σ of what the calibration leaves of the bias change since T₀, m/s².
 * @param u        the calibration's uncertainty (not empty)
 * @param temp_c   sensor temperature at t, °C
 * @param temp0_c  at the pre-flight period, °C
 * @param temp1_c  at the post-flight period, °C (used when bridge_u > 0)
 * @param bridge_u (t − t₀)/(t₁ − t₀) with the drift correction, else 0
 */
[[nodiscard]] double thermal_calibration_sigma_mps2(const ThermalBiasUncertainty& u, double temp_c, double temp0_c,
                                                    double temp1_c, double bridge_u);

}  // namespace strapgrav
