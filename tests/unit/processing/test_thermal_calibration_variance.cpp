// What a thermal calibration leaves of the thermal drift, from its own
// coefficient σ (engine/processing/thermal_calibration_variance.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/processing/held_bias_variance.hpp"
#include "engine/processing/thermal_calibration_variance.hpp"

using namespace strapgrav;

namespace {

/// A degree-2 uncertainty about 35 °C over 15–55 °C.
ThermalBiasUncertainty quadratic() {
  ThermalBiasUncertainty u;
  u.ref_c = 35.0;
  u.temp_min_c = 15.0;
  u.temp_max_c = 55.0;
  u.coeff_sigmas_mps2 = {1e-5, 2e-8, 3e-10};
  return u;
}

}  // namespace

TEST(ThermalCalibrationVariance, PropagatesTheCoefficientSigmasToTheChangeSinceThePark) {
  const ThermalBiasUncertainty u = quadratic();
  // No change of temperature, no change of bias (c₀ cancels).
  EXPECT_DOUBLE_EQ(thermal_calibration_sigma_mps2(u, 40.0, 40.0, 40.0, 0.0), 0.0);
  // T₀ = 30, T = 45: d₁ = 15, d₂ = 10² − 5² = 75.
  const double expect = std::hypot(2e-8 * 15.0, 3e-10 * 75.0);
  EXPECT_NEAR(thermal_calibration_sigma_mps2(u, 45.0, 30.0, 30.0, 0.0), expect, 1e-15);
  // The drift correction ties the product to the post-flight temperature:
  // at t₁ (u = 1) nothing is left when T = T(t₁).
  EXPECT_NEAR(thermal_calibration_sigma_mps2(u, 45.0, 30.0, 45.0, 1.0), 0.0, 1e-18);
  EXPECT_NEAR(thermal_calibration_sigma_mps2(u, 45.0, 30.0, 45.0, 0.5), 0.5 * expect, 1e-15);
  // Clamped to the calibrated range, as the correction is.
  EXPECT_DOUBLE_EQ(thermal_calibration_sigma_mps2(u, 70.0, 30.0, 30.0, 0.0),
                   thermal_calibration_sigma_mps2(u, 55.0, 30.0, 30.0, 0.0));
  // Without a statement, nothing.
  EXPECT_DOUBLE_EQ(thermal_calibration_sigma_mps2({}, 45.0, 30.0, 30.0, 0.0), 0.0);
}

TEST(ThermalCalibrationVariance, TakesTheZBiasCurveOfAThermalDocument) {
  CalibrationDocument doc;
  EXPECT_TRUE(thermal_calibration_uncertainty(doc).empty());  // not thermal
  doc.method = CalibrationMethod::Thermal;
  ThermalCalibration t;
  t.model = "bsc";
  t.ref_c = 33.0;
  t.temp_min_c = 14.0;
  t.temp_max_c = 52.0;
  t.parameter_names = {"bias_x", "bias_y", "bias_z"};
  t.coeff_sigmas = {{1, 2, 3}, {4, 5, 6}, {7e-6, 8e-8, 9e-10}};
  doc.thermal = t;
  const ThermalBiasUncertainty u = thermal_calibration_uncertainty(doc);
  ASSERT_FALSE(u.empty());
  EXPECT_EQ(u.coeff_sigmas_mps2, (std::vector<double>{7e-6, 8e-8, 9e-10}));
  EXPECT_DOUBLE_EQ(u.ref_c, 33.0);
  EXPECT_DOUBLE_EQ(u.temp_max_c, 52.0);
  // A fit without redundancy states nothing.
  doc.thermal->coeff_sigmas[2][1] = std::nan("");
  EXPECT_TRUE(thermal_calibration_uncertainty(doc).empty());
  // The 1-D approach: its own coefficients.
  doc.thermal->model = "zbias";
  doc.thermal->zbias_coeff_sigmas = {1e-6, 2e-8};
  EXPECT_EQ(thermal_calibration_uncertainty(doc).coeff_sigmas_mps2, (std::vector<double>{1e-6, 2e-8}));
}

// A configured fraction is kept; otherwise the calibration's statement
// replaces it, and resolve_thermal_residual leaves the fraction unset.
TEST(ThermalCalibrationVariance, ResolvesBeforeTheFraction) {
  FilterImuModel m;
  resolve_thermal_calibration(m, quadratic());
  resolve_thermal_residual(m, true);
  EXPECT_FALSE(m.accel_z_thermal_calibration.empty());
  EXPECT_TRUE(std::isnan(m.accel_thermal_residual));
  FilterImuModel configured;
  configured.accel_thermal_residual = 0.2;
  resolve_thermal_calibration(configured, quadratic());
  resolve_thermal_residual(configured, true);
  EXPECT_TRUE(configured.accel_z_thermal_calibration.empty());
  EXPECT_DOUBLE_EQ(configured.accel_thermal_residual, 0.2);
}

// The held vertical σ with a calibration statement: the fit's σ inside the
// calibrated range, plus the profile's whole drift beyond it (the
// correction is held at the range's end).
TEST(ThermalCalibrationVariance, HeldSigmaCarriesTheFitAndTheDriftBeyondTheRange) {
  std::vector<SmoothedEpoch> epochs;
  for (int k = 0; k <= 100; ++k) {
    SmoothedEpoch e;
    e.nav.time_s = 100.0 * k;
    e.temp_c = k <= 10 ? 30.0 : 30.0 + 0.4 * (k - 10);  // 30 °C parked, then up to 66 °C
    epochs.push_back(e);
  }
  const std::vector<TimeInterval> statics{{0.0, 1000.0}};
  FilterImuModel m;
  m.accel_bias_vs_temp[2].ref_c = 20.0;
  m.accel_bias_vs_temp[2].coeffs = {1.5e-5};  // 1.5 µg/°C
  resolve_thermal_calibration(m, quadratic());  // range 15–55 °C
  resolve_thermal_residual(m, true);
  const std::vector<double> t{500.0, 3000.0, 8000.0};  // 30, 38, 58 °C
  const std::vector<double> sd = held_bias_sigma_mps2(epochs, t, statics, m, false);
  const ThermalBiasUncertainty u = quadratic();
  EXPECT_DOUBLE_EQ(sd[0], 0.0);
  EXPECT_NEAR(sd[1], thermal_calibration_sigma_mps2(u, 38.0, 30.0, 30.0, 0.0), 1e-15);
  // 58 °C: the fit at 55 °C and 3 °C of the profile's 1.5 µg/°C beyond it.
  EXPECT_NEAR(sd[2], std::hypot(thermal_calibration_sigma_mps2(u, 55.0, 30.0, 30.0, 0.0), 3.0 * 1.5e-5), 1e-12);
  // Without the statement, the fraction of the profile's drift: far more.
  FilterImuModel fraction = m;
  fraction.accel_z_thermal_calibration = {};
  resolve_thermal_residual(fraction, true);
  EXPECT_GT(held_bias_sigma_mps2(epochs, t, statics, fraction, false)[1], 3.0 * sd[1]);
}

namespace {

/// Two layers at 20 and 40 °C measured 10 h apart, nodes every 10 °C (the
/// middle node half of each), white noise 0.1 and 0.2 µg; the wander of
/// q_b = 2 µg²/h with τ_c = 8 h.
ThermalBiasUncertainty two_layer_table() {
  ThermalBiasUncertainty u;
  LutThermalLayers& l = u.table_layers;
  l.temp_c = {20.0, 40.0};
  l.time_s = {0.0, 36000.0};
  l.white_sigma_mps2 = {0.1 * kMicroG_mps2, 0.2 * kMicroG_mps2};
  l.node_temp_c = {20.0, 30.0, 40.0};
  l.level_z_weights.resize(3, 2);
  l.level_z_weights << 1.0, 0.0, 0.5, 0.5, 0.0, 1.0;
  u.temp_min_c = 20.0;
  u.temp_max_c = 40.0;
  set_lab_wander(u, 2.0 * kMicroG_mps2 * kMicroG_mps2 / 3600.0, 8.0 * 3600.0);
  return u;
}

}  // namespace

// A table's statement: the lab session's wander between the layers'
// times (the semivariogram of the Gauss–Markov bias) and the layers' white
// noise, for the contrast of the layer weights at T, T₀ and T₁.
TEST(ThermalCalibrationVariance, StatesTheLabWanderBetweenATablesLayers) {
  ThermalBiasUncertainty u = two_layer_table();
  ASSERT_TRUE(u.is_table());
  ASSERT_FALSE(u.empty());
  const double ug = kMicroG_mps2, q = u.lab_wander_psd_mps2sq_per_hz, tau = u.lab_wander_tau_s;
  // From the 20-°C layer to the 40-°C one: 2γ(10 h) + both white noises,
  // γ(Δt) = (q·τ/2)(1 − e^{−Δt/τ}).
  const double gamma = 0.5 * q * tau * (1.0 - std::exp(-36000.0 / tau));
  const double expect = std::sqrt(2.0 * gamma + std::pow(0.1 * ug, 2) + std::pow(0.2 * ug, 2));
  EXPECT_NEAR(thermal_calibration_sigma_mps2(u, 40.0, 20.0, 20.0, 0.0), expect, 1e-6 * expect);
  // Half-way in temperature: the contrast is (−½, ½).
  const double half = std::sqrt(0.5 * gamma + 0.25 * (std::pow(0.1 * ug, 2) + std::pow(0.2 * ug, 2)));
  EXPECT_NEAR(thermal_calibration_sigma_mps2(u, 30.0, 20.0, 20.0, 0.0), half, 1e-6 * half);
  // Same temperature, nothing; tied to T₁ = T at u = 1, nothing.
  EXPECT_DOUBLE_EQ(thermal_calibration_sigma_mps2(u, 33.0, 33.0, 33.0, 0.0), 0.0);
  EXPECT_NEAR(thermal_calibration_sigma_mps2(u, 40.0, 20.0, 40.0, 1.0), 0.0, 1e-12 * ug);
  // Clamped to the table's range, as the correction is.
  EXPECT_DOUBLE_EQ(thermal_calibration_sigma_mps2(u, 55.0, 20.0, 20.0, 0.0),
                   thermal_calibration_sigma_mps2(u, 40.0, 20.0, 20.0, 0.0));
  // Without τ_c the wander is the random walk: γ = q·Δt/2.
  set_lab_wander(u, q, 0.0);
  const double rw = std::sqrt(q * 36000.0 + std::pow(0.1 * ug, 2) + std::pow(0.2 * ug, 2));
  EXPECT_NEAR(thermal_calibration_sigma_mps2(u, 40.0, 20.0, 20.0, 0.0), rw, 1e-6 * rw);
}

// A look-up table document hands its layers over, and the filter's bias
// model of the sensor is what the lab's wander is taken to be.
TEST(ThermalCalibrationVariance, TakesALookUpTablesLayersAndTheFiltersWanderModel) {
  CalibrationDocument doc;
  doc.method = CalibrationMethod::Lut;
  doc.lut = LookupTable{};
  EXPECT_TRUE(thermal_calibration_uncertainty(doc).empty());  // a table without layers states nothing
  doc.lut->layers = two_layer_table().table_layers;
  doc.lut->temp_min_c = 20.0;
  doc.lut->temp_max_c = 40.0;
  const ThermalBiasUncertainty u = thermal_calibration_uncertainty(doc);
  ASSERT_TRUE(u.is_table());
  EXPECT_DOUBLE_EQ(u.temp_max_c, 40.0);
  FilterImuModel m = filter_imu_model("navigation-grade");
  EXPECT_DOUBLE_EQ(m.accel_bias_corr_time_s, 8.0 * 3600.0);
  resolve_thermal_calibration(m, u);
  const ThermalBiasUncertainty& r = m.accel_z_thermal_calibration;
  EXPECT_DOUBLE_EQ(r.lab_wander_psd_mps2sq_per_hz, m.accel_bias_rw_mps2_per_rts * m.accel_bias_rw_mps2_per_rts);
  EXPECT_DOUBLE_EQ(r.lab_wander_tau_s, 8.0 * 3600.0);
  // The steady variance q·τ/2 is the profile's Gauss–Markov σ² (1.076 µg for B = 1 µg).
  EXPECT_NEAR(std::sqrt(0.5 * r.lab_wander_psd_mps2sq_per_hz * r.lab_wander_tau_s) / kMicroG_mps2,
              kGaussMarkovSigmaPerBiasInstability, 1e-9);
}
