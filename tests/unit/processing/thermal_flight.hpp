// The flights of issue 16 (accuracy with the whole sensor), shared by the
// acceptance test and the error budget: 4-h surveys with the documented
// navigation-grade profile as it is, a sensor temperature that follows a
// real cabin, and a thermal BSC from a separate simulated lab session of the
// same sensor model at a temperature schedule of its own. Its simulated
// flight processed as a caller likes (ThermalFlight, ThermalRun) and the σ of
// a calibrated flight serve test_sigma_honesty's shorter flights too.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>

#include "engine/analysis/product_evaluation.hpp"
#include "engine/calibration/calibration.hpp"
#include "engine/processing/cross_coupling_variance.hpp"
#include "engine/processing/process.hpp"
#include "engine/processing/thermal_calibration_variance.hpp"
#include "engine/simulation/simulator.hpp"
#include "tests/unit/lab_bsc.hpp"
#include "tests/unit/survey_scenario.hpp"

namespace strapgrav::test {

/// The seeds of the acceptance flights (listed, none chosen: the first five).
inline constexpr unsigned kThermalSeeds[] = {161u, 162u, 163u, 164u, 165u};

/// True when STRAPGRAV_LONG is set (the whole 300-Hz form).
inline bool long_run() { return std::getenv("STRAPGRAV_LONG") != nullptr; }

/**
 * @brief A crew's cabin for a flight: drawn from the seed (so that no
 *        temperature history is chosen), on the flight's own times.
 *
 * The IMU is powered on 20 min before the pre-flight park in a cabin
 * heated on the apron (30–42 °C); its electronics warm it 8–12 °C above
 * that with τ = 20 min (settled after about an hour, as a crew's IMU does).
 * After take-off the cabin cools by 10–20 °C over the climb and the next
 * 40 min (the sensor lags its housing); on the lines it swings by ±2–4 °C
 * with a period of 50–90 min (heating cycles, sun); on the descent and the
 * hot apron the sensor warms back to 2–6 °C below its pre-flight value by
 * the end of the post-flight park.
 */
inline TemperatureProfileSpec cabin_temperature(const FlightPath& path, unsigned seed) {
  std::mt19937 rng(seed * 7919u + 16u);
  auto uniform = [&rng](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  TemperatureProfileSpec t;
  t.ambient_c = uniform(30.0, 42.0);
  t.operating_c = t.ambient_c + uniform(8.0, 12.0);
  t.warmup_tau_s = 1200.0;
  t.power_on_s = path.static_pre.t_start_s - 1200.0;
  const double cooling_c = uniform(10.0, 20.0);
  const double swing_c = uniform(2.0, 4.0);
  const double period_s = uniform(3000.0, 5400.0);
  const double phase = uniform(0.0, 2.0 * M_PI);
  const double back_c = -uniform(2.0, 6.0);
  const double takeoff_s = path.static_pre.t_end_s + 120.0;
  const double cooled_s = takeoff_s + 3000.0;
  const double descent_s = path.static_post.t_start_s - 1200.0;
  t.cabin_t_s = {takeoff_s};
  t.cabin_c = {0.0};
  for (double x = cooled_s; x < descent_s; x += 300.0) {
    t.cabin_t_s.push_back(x);
    t.cabin_c.push_back(-cooling_c + swing_c * std::sin(2.0 * M_PI * (x - cooled_s) / period_s + phase));
  }
  t.cabin_t_s.push_back(path.static_post.t_end_s);
  t.cabin_c.push_back(back_c);
  return t;
}

/// A 4-h survey (12 lines of 70 km, 15-min parks) with the navigation-grade
/// profile as documented and the cabin of its seed; 300 Hz in the long
/// form, 100 Hz bounded.
inline Scenario thermal_survey(unsigned seed) {
  Scenario s = survey_scenario(12, 70.0, seed);
  s.imu_rate_hz = long_run() ? 300.0 : 100.0;
  s.airport.static_pre_s = 900;
  s.airport.static_post_s = 900;
  const Simulation planned(s);  // the times of the parks (the temperature changes no path)
  s.temperature = cabin_temperature(planned.path(), seed);
  return s;
}

/**
 * @brief The lab's thermal BSC of the flight's sensor model: METHODS.md's
 *        session (26 poses × 3, 1 min each, 3 h settling) at a schedule of
 *        its own, 15/25/35/45/55 °C (the flights' sensor spans 20–54 °C),
 *        with its own seed (weeks before: its own bias-instability and noise
 *        realisation), fitted as `calibrate --method thermal --model bsc`.
 */
inline CalibrationDocument separate_lab_thermal_bsc(const Scenario& flight, unsigned lab_seed) {
  return lab_thermal_bsc(flight.imu, flight.lab_errors, lab_seed, {15.0, 25.0, 35.0, 45.0, 55.0});
}

/**
 * @brief The lab's look-up table of the flight's sensor model: METHODS.md's
 *        64-h two-axis session (tests/data/lab_lut_64h.json: 15 set points
 *        −1 … 52 °C about 4.2 h apart, level poses and the 114-pose grid)
 *        with its own seed, built as `calibrate --method lut` does (its
 *        defaults: TRP, 2 °C nodes smoothed over 6 °C).
 */
inline CalibrationDocument separate_lab_lut(const Scenario& flight, unsigned lab_seed) {
  return lab_lut(flight.imu, flight.lab_errors, lab_seed);
}

/// One processed flight and its accuracy on the lines.
struct ThermalRun {
  ProcessResult result;
  ProductAccuracy accuracy;
  Eigen::Vector3d ratio = Eigen::Vector3d::Zero();  ///< RMS error / RMS σ, N E D
  double temp_min_c = 0.0, temp_max_c = 0.0;        ///< sensor temperature range of the flight
};

/// A simulated flight, processed as often as a caller likes.
struct ThermalFlight {
  explicit ThermalFlight(const Scenario& s) : sim(s), rec(simulate_to_memory(sim)) {}
  Simulation sim;            ///< the flown scenario
  SimulatedRecordings rec;   ///< its recordings and truth

  [[nodiscard]] ThermalRun process(const std::function<void(ProcessingConfig&)>& tweak = {},
                                   const ImuCorrection& correction = {}) const {
    FlightData d;
    d.imu = rec.imu;
    d.gnss = rec.gnss;
    d.imu_dt_s = 1.0 / sim.scenario().imu_rate_hz;
    d.has_temperature = true;
    ProcessingConfig cfg = processing_config_from_json(processing_config_for(sim));
    if (tweak) tweak(cfg);
    ThermalRun r;
    r.result = process_flight(d, cfg, correction);
    r.accuracy = evaluate_product(r.result.products.rows, rec.truth, cfg.filter_length_s, r.result.statics);
    r.ratio = r.accuracy.rms_error_mgal.cwiseQuotient(r.accuracy.rms_sigma_mgal);
    r.temp_min_c = r.temp_max_c = rec.imu.front().temp_c;
    for (const ImuSample& x : rec.imu) {
      r.temp_min_c = std::min(r.temp_min_c, x.temp_c);
      r.temp_max_c = std::max(r.temp_max_c, x.temp_c);
    }
    return r;
  }
};

/// How `process --calibration` resolves the σ for a thermal document: the
/// calibration's thermal uncertainty (of the z bias curve), the thermal
/// residual and the cross-coupling σ it resolves; no drift correction.
inline std::function<void(ProcessingConfig&)> sigma_as_calibrated(const CalibrationDocument& doc) {
  const double coupling_rad = calibration_cross_coupling_sigma_rad(doc);
  const ThermalBiasUncertainty thermal = thermal_calibration_uncertainty(doc);
  return [coupling_rad, thermal](ProcessingConfig& c) {
    resolve_thermal_calibration(c.imu, thermal);
    resolve_thermal_residual(c.imu, true);
    resolve_cross_coupling_sigma(c.imu, coupling_rad);
  };
}

/// How `process --calibration` processes a flight with a thermal document:
/// the σ of sigma_as_calibrated, and the closure's linear drift correction.
inline std::function<void(ProcessingConfig&)> processed_as_calibrated(const CalibrationDocument& doc) {
  return [sigma = sigma_as_calibrated(doc)](ProcessingConfig& c) {
    sigma(c);
    c.drift_correction = true;
  };
}

/// One line of figures.
inline void print_run(const std::string& what, const ThermalRun& r) {
  const auto& a = r.accuracy;
  const Closure& cl = r.result.products.closure;
  std::printf("%s: %.1f-%.1f degC; error RMS N/E/D %.3f %.3f %.3f mGal (mean D %.3f), sigma RMS %.3f %.3f %.3f, "
              "ratio %.2f %.2f %.2f; closure %.2f mGal over %.2f h; %zu samples\n",
              what.c_str(), r.temp_min_c, r.temp_max_c, a.rms_error_mgal.x(), a.rms_error_mgal.y(),
              a.rms_error_mgal.z(), a.mean_error_mgal.z(), a.rms_sigma_mgal.x(), a.rms_sigma_mgal.y(),
              a.rms_sigma_mgal.z(), r.ratio.x(), r.ratio.y(), r.ratio.z(), cl.closure_mgal, cl.duration_h,
              a.samples);
}

/// RMS figures pooled over several flights' line samples.
struct PooledFigures {
  Eigen::Vector3d sum_sq_error = Eigen::Vector3d::Zero();  ///< Σ n·RMS² of the error, N E D
  Eigen::Vector3d sum_sq_sigma = Eigen::Vector3d::Zero();  ///< Σ n·RMS² of σ, N E D
  double samples = 0.0;                                    ///< Σ n (line samples)

  /// Adds one flight.
  void add(const ThermalRun& r) {
    const double n = static_cast<double>(r.accuracy.samples);
    sum_sq_error += r.accuracy.rms_error_mgal.cwiseProduct(r.accuracy.rms_error_mgal) * n;
    sum_sq_sigma += r.accuracy.rms_sigma_mgal.cwiseProduct(r.accuracy.rms_sigma_mgal) * n;
    samples += n;
  }
  /// Error RMS, N E D, mGal.
  [[nodiscard]] Eigen::Vector3d rms_error() const { return (sum_sq_error / samples).cwiseSqrt(); }
  /// σ RMS, N E D, mGal.
  [[nodiscard]] Eigen::Vector3d rms_sigma() const { return (sum_sq_sigma / samples).cwiseSqrt(); }
  /// Error RMS / σ RMS, N E D.
  [[nodiscard]] Eigen::Vector3d ratio() const { return rms_error().cwiseQuotient(rms_sigma()); }
};

}  // namespace strapgrav::test
