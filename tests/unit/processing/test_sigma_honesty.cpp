// Issue 13 defect 9: the stated σ of the product against its real errors
// (σ ratio = RMS error / RMS σ on the lines), per component N, E, D, on
// short simulated flights with the documented navigation-grade profile under
// its default (warming) temperature profile, uncalibrated and calibrated.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "engine/analysis/product_evaluation.hpp"
#include "engine/calibration/calibration.hpp"
#include "engine/core/units.hpp"
#include "engine/processing/process.hpp"
#include "engine/simulation/simulator.hpp"
#include "tests/unit/lab_bsc.hpp"

using namespace strapgrav;

namespace {

/// A 1.4-h survey (3 lines of 40 km, 10-min parks) with the whole documented
/// navigation-grade profile and the default sensor temperature profile
/// (warm-up from 15 °C towards 35 °C: about 8 °C over the flight).
Scenario realistic_survey(unsigned seed) {
  Scenario s;
  s.seed = seed;
  s.airport.static_pre_s = 600;
  s.airport.static_post_s = 600;
  s.airport.taxi_m = 300;
  s.pattern.lines = 3;
  s.pattern.length_km = 40;
  s.pattern.spacing_km = 5;
  s.pattern.ties = 0;
  s.pattern.altitude_m = 2500;
  s.pattern.start_lat_deg = 50.03;
  s.pattern.start_lon_deg = 10.03;
  s.gravity.origin_lat_deg = 50.2;
  s.gravity.origin_lon_deg = 10.2;
  s.gravity.extent_km = 120;
  s.gravity.seed = seed;
  s.turbulence.vertical_accel_rms_mps2 = 0.3;
  s.turbulence.roll_rms_deg = 1.0;
  s.turbulence.pitch_rms_deg = 0.4;
  s.imu = imu_profile("navigation-grade");
  return s;
}

struct SigmaRun {
  ProcessResult result;
  ProductAccuracy accuracy;
  Eigen::Vector3d ratio = Eigen::Vector3d::Zero();  ///< RMS error / RMS σ, N E D
};

SigmaRun run(const Scenario& s, const std::function<void(ProcessingConfig&)>& tweak = {},
             const ImuCorrection& correction = {}) {
  const Simulation sim(s);
  const SimulatedRecordings rec = simulate_to_memory(sim);
  FlightData d;
  d.imu = rec.imu;
  d.gnss = rec.gnss;
  d.imu_dt_s = 1.0 / s.imu_rate_hz;
  d.has_temperature = true;
  ProcessingConfig cfg = processing_config_from_json(processing_config_for(sim));
  if (tweak) tweak(cfg);
  SigmaRun r;
  r.result = process_flight(d, cfg, correction);
  r.accuracy = evaluate_product(r.result.products.rows, rec.truth, cfg.filter_length_s, r.result.statics);
  r.ratio = r.accuracy.rms_error_mgal.cwiseQuotient(r.accuracy.rms_sigma_mgal);
  return r;
}

void print(const char* what, const SigmaRun& r) {
  const auto& a = r.accuracy;
  const Closure& cl = r.result.products.closure;
  std::printf("%s: error RMS N/E/D %.2f %.2f %.2f mGal (mean D %.2f), sigma RMS %.2f %.2f %.2f, "
              "ratio %.2f %.2f %.2f; closure %.2f mGal over %.2f h\n",
              what, a.rms_error_mgal.x(), a.rms_error_mgal.y(), a.rms_error_mgal.z(), a.mean_error_mgal.z(),
              a.rms_sigma_mgal.x(), a.rms_sigma_mgal.y(), a.rms_sigma_mgal.z(), r.ratio.x(), r.ratio.y(),
              r.ratio.z(), cl.closure_mgal, cl.duration_h);
}

CalibrationHook thermal_bsc_of(const Scenario& flight, unsigned lab_seed) {
  return make_calibration_hook(test::lab_thermal_bsc(flight.imu, flight.lab_errors, lab_seed),
                               1.0 / flight.imu_rate_hz);
}

}  // namespace

TEST(SigmaHonesty, Measure) {
  for (unsigned seed : {21u}) {
    const Scenario s = realistic_survey(seed);
    print("uncalibrated, no thermal term (before)", run(s, [](ProcessingConfig& c) { c.imu.accel_thermal_residual = 0.0; }));
    print("uncalibrated", run(s));
    const CalibrationHook cal = thermal_bsc_of(s, seed + 1000u);
    auto calibrated = [](ProcessingConfig& c) { resolve_thermal_residual(c.imu, true); };
    print("thermal BSC", run(s, calibrated, cal.correct));
    print("thermal BSC, drift-corrected", run(s, [&](ProcessingConfig& c) { calibrated(c); c.drift_correction = true; }, cal.correct));
  }
}
