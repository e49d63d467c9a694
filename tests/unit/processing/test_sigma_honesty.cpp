// Issue 13 defect 9: the stated σ of the product against its real errors
// (σ ratio = RMS error / RMS σ on the lines), per component N, E, D, on
// short simulated flights with the documented navigation-grade profile under
// its default (warming) temperature profile, uncalibrated and calibrated.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/core/units.hpp"
#include "tests/unit/processing/thermal_flight.hpp"

using namespace strapgrav;

namespace {

/// A 1.4-h survey (3 lines of 40 km, 10-min parks) with the whole documented
/// navigation-grade profile and the default sensor temperature profile
/// (warm-up from 15 °C towards 35 °C: about 8 °C over the flight).
Scenario realistic_survey(unsigned seed) { return test::survey_scenario(3, 40.0, seed); }

/// A simulated flight, processed as often as a test likes.
using Flight = test::ThermalFlight;
/// One processed flight and its accuracy on the lines.
using SigmaRun = test::ThermalRun;

void print(const char* what, const SigmaRun& r) {
  const auto& a = r.accuracy;
  const Closure& cl = r.result.products.closure;
  std::printf("%s: error RMS N/E/D %.2f %.2f %.2f mGal (mean D %.2f), sigma RMS %.2f %.2f %.2f, "
              "ratio %.2f %.2f %.2f; closure %.2f mGal over %.2f h; %zu warnings\n",
              what, a.rms_error_mgal.x(), a.rms_error_mgal.y(), a.rms_error_mgal.z(), a.mean_error_mgal.z(),
              a.rms_sigma_mgal.x(), a.rms_sigma_mgal.y(), a.rms_sigma_mgal.z(), r.ratio.x(), r.ratio.y(),
              r.ratio.z(), cl.closure_mgal, cl.duration_h, r.result.warnings.size());
  for (const ProductWarning& w : r.result.warnings) std::printf("  warning [%s] %s\n", w.code.c_str(), w.message.c_str());
}

/// The ratio band of an honest σ: the error RMS within 0.5…2 times the stated σ.
void expect_honest(const SigmaRun& r, const char* what) {
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(r.ratio[k], 0.5) << what << ", component " << "NED"[k];
    EXPECT_LT(r.ratio[k], 2.0) << what << ", component " << "NED"[k];
  }
}

bool has_warning(const SigmaRun& r, const std::string& code) {
  for (const ProductWarning& w : r.result.warnings)
    if (w.code == code) return true;
  return false;
}

/// The lab's thermal BSC of the flight's unit, and its hook.
struct LabCalibration {
  CalibrationDocument doc;
  CalibrationHook hook;
};

LabCalibration thermal_bsc_of(const Scenario& flight, unsigned lab_seed) {
  CalibrationDocument doc = test::lab_thermal_bsc(flight.imu, flight.lab_errors, lab_seed);
  CalibrationHook hook = make_calibration_hook(doc, 1.0 / flight.imu_rate_hz);
  return {std::move(doc), std::move(hook)};
}

/// How `process --calibration` sets the thermal residual for a thermal
/// document (the cross-coupling σ stays the class figure: a calibration
/// that does not fit, or none, is what the callers model).
void thermally_calibrated(ProcessingConfig& c) { resolve_thermal_residual(c.imu, true); }

}  // namespace

// σ ratios of the documented navigation-grade profile, warming sensor,
// uncalibrated and with the lab's thermal BSC (METHODS.md's 19-h session),
// with and without the drift correction. Measured (seed 21): uncalibrated
// 1.43 / 0.80 / 0.55 (N/E/D; D 5.20 with neither the thermal nor the
// cross-coupling term: 3.50 mGal of error against σ 0.67; the unit's
// cross-coupling, +2.9 mGal, and its thermal drift partly cancel here);
// thermal BSC 1.71 / 1.01 / 1.16, drift-corrected 1.71 / 1.01 / 1.27 with the
// calibration's own thermal σ (0.95 / 1.26 with 8 % of the profile's drift).
TEST(SigmaHonesty, RatiosWithinBandUncalibratedAndCalibrated) {
  const Scenario s = realistic_survey(21);
  const Flight flight(s);
  const SigmaRun before = flight.process([](ProcessingConfig& c) {
    c.imu.accel_thermal_residual = 0.0;
    c.imu.accel_cross_coupling_sigma_rad = 0.0;
  });
  print("uncalibrated, no thermal or cross-coupling term (the sigma before issue 13)", before);
  EXPECT_GT(before.ratio.z(), 2.0);  // what the thermal term is for
  const SigmaRun raw = flight.process();
  print("uncalibrated", raw);
  expect_honest(raw, "uncalibrated");
  const LabCalibration cal = thermal_bsc_of(s, 1021u);
  const auto calibrated = test::sigma_as_calibrated(cal.doc);
  EXPECT_LT(calibration_cross_coupling_sigma_rad(cal.doc), 0.5 * kArcsec_rad);  // the lab's σ, not the class's 7″
  const SigmaRun bsc = flight.process(calibrated, cal.hook.correct);
  print("thermal BSC", bsc);
  expect_honest(bsc, "thermal BSC");
  const SigmaRun corrected = flight.process(test::processed_as_calibrated(cal.doc), cal.hook.correct);
  print("thermal BSC, drift-corrected", corrected);
  expect_honest(corrected, "thermal BSC, drift-corrected");
  // Clean runs: the closure is within what σ allows.
  for (const SigmaRun* r : {&raw, &bsc, &corrected}) EXPECT_FALSE(has_warning(*r, "closure_exceeds_sigma"));
  // The uncalibrated σ is honest but mostly the thermal drift: said so.
  EXPECT_TRUE(has_warning(raw, "sigma_dominated_by_thermal_drift"));
  EXPECT_FALSE(has_warning(bsc, "sigma_dominated_by_thermal_drift"));
}

// The same survey at a constant sensor temperature (narrowed: no thermal
// drift, so the thermal term cannot cover for anything), uncalibrated: the
// accelerometers' cross-coupling is the largest vertical error (the z
// accelerometer sees the change of pitch between the ground and cruise,
// cross_coupling_variance.hpp). Measured (seed 21): D error 3.04 mGal (mean
// 2.93) against σ 0.67 before the cross-coupling term (ratio 4.51), σ 2.18
// with it (ratio 1.39); with the accelerometer misalignment removed from the
// simulated unit, the error is 0.85 mGal.
TEST(SigmaHonesty, RatiosWithinBandAtAConstantTemperatureUncalibrated) {
  Scenario s = realistic_survey(21);
  s.temperature.ambient_c = 35.0;
  s.temperature.operating_c = 35.0;
  const Flight flight(s);
  const SigmaRun before = flight.process([](ProcessingConfig& c) { c.imu.accel_cross_coupling_sigma_rad = 0.0; });
  print("constant temperature, uncalibrated, no cross-coupling term", before);
  EXPECT_GT(before.ratio.z(), 2.0);  // what the cross-coupling term is for
  const SigmaRun raw = flight.process();
  print("constant temperature, uncalibrated", raw);
  expect_honest(raw, "constant temperature, uncalibrated");
  EXPECT_FALSE(has_warning(raw, "closure_exceeds_sigma"));
  EXPECT_FALSE(has_warning(raw, "sigma_dominated_by_thermal_drift"));
}

// An uncorrected bias drift the σ does not hold gets the closure warning,
// with its figures: (a) the uncalibrated flight processed as if a thermal
// calibration had removed the drift (a calibration that does not fit);
// (b) a unit whose z accelerometer drifts ten times its class (15 µg/°C),
// processed with its class's profile.
TEST(SigmaHonesty, UncorrectedBiasDriftWarns) {
  const Scenario s = realistic_survey(21);
  const SigmaRun claimed = Flight(s).process(thermally_calibrated);
  print("uncalibrated, processed as thermally calibrated", claimed);
  ASSERT_TRUE(has_warning(claimed, "closure_exceeds_sigma"));
  for (const ProductWarning& w : claimed.result.warnings)
    if (w.code == "closure_exceeds_sigma") {
      EXPECT_NEAR(w.figures["closure_mgal"].get<double>(), claimed.result.products.closure.closure_mgal, 1e-9);
      EXPECT_GT(std::abs(w.figures["closure_mgal"].get<double>()),
                kClosureSigmaFactor * w.figures["sigma_closure_mgal"].get<double>());
      EXPECT_NE(w.message.find("mGal/h"), std::string::npos) << w.message;
    }
  Scenario worse = s;
  for (double& c : worse.imu.accel.bias_vs_temp[2].coeffs) c *= 10.0;
  const SigmaRun drifting = Flight(worse).process();
  print("z accelerometer drifting 10x its class", drifting);
  EXPECT_TRUE(has_warning(drifting, "closure_exceeds_sigma"));
}

// An absurd product is refused, with the figure.
TEST(SigmaHonesty, AbsurdProductIsRefused) {
  std::vector<ProductRow> rows(3);
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i].time_s = 100.0 + static_cast<double>(i);
  EXPECT_NO_THROW(check_product_bounds(rows));
  rows[1].dg_mgal.z() = -2500.0;
  rows[2].dg_mgal.x() = std::nan("");  // cut (parked): not a value
  try {
    check_product_bounds(rows);
    FAIL() << "an absurd product was accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("dgd reaches -2500.0 mGal at t = 101.0 s"), std::string::npos) << m;
  }
}

