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
 * A look-up table states no polynomial: its value at T is a weighted sum
 * of its temperature layers, w(T)·v (lookup_table.hpp, LutThermalLayers),
 * and each layer was measured at its own time t_j of the lab session, so
 * the session's in-run wander b(t) is in the table as b(t_j) per layer (the
 * 64-h session of METHODS.md steps through 15 set points about 4 h apart:
 * ±1 µg of wiggle along T, tests/unit/calibration/test_calibration_lut.cpp).
 * With the contrast a = w(T) − (1 − u)·w(T₀) − u·w(T₁) (Σ a_j = 0, each
 * row of weights sums to 1):
 *
 *   σ²(t) = −Σ_j Σ_k a_j a_k γ(|t_j − t_k|) + Σ_j a_j² σ_w,j²,
 *
 * γ the semivariogram of the filter's bias model of the same sensor
 * (Gauss–Markov, q_b·τ_c/2·(1 − e^{−Δt/τ_c}); a random walk q_b·Δt/2
 * without τ_c) and σ_w,j the layer's white noise (the table's fit RMS over
 * √(holds near level)).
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
/// BSSC or 1-D zbias model) or of a look-up table with temperature layers
/// (the wander's q_b and τ_c are the filter's, resolve_thermal_calibration);
/// empty for any other document.
[[nodiscard]] ThermalBiasUncertainty thermal_calibration_uncertainty(const CalibrationDocument& doc);

/**
 * @brief Takes the lab session's bias wander (random-walk density q_b,
 *        correlation time τ_c; 0: a random walk) for a table's statement,
 *        with the semivariogram between its layers.
 */
void set_lab_wander(ThermalBiasUncertainty& u, double psd_mps2sq_per_hz, double tau_s);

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
