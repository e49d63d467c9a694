/**
 * @file bias_change_study.hpp
 * @brief The error-propagation study of in-flight accelerometer bias changes
 *        (issue 4, part 5; METHODS.md, "System analysis", error-propagation
 *        simulation): how much of a bias change on a survey line the
 *        processing puts into the gravity product and how much into its
 *        bias estimate.
 *
 * ## Method
 * A scenario (engine/scenario.hpp) is simulated once into memory (exact
 * sensor measurements from the spline truth, plus the scenario's own sensor
 * and GNSS errors). It is processed as flown — the baseline — and again
 * with one bias change injected into the accelerometer increments, through
 * the processing's IMU-correction hook (process_flight()'s ImuCorrection):
 * Δv_b += Δb(t_mid)·dt, with t_mid the middle of each IMU interval (exact for
 * steps and ramps). Everything else is identical, so the differences
 * between the two runs are the response to the change alone:
 * - in gravity: Δg_D(t) = δg_D(injected) − δg_D(baseline) of the product
 *   (gravity.csv rows, low-passed by the product filter of length L);
 * - in the bias estimate: Δb̂_D(t) = (C_b^n (b̂(injected) − b̂(baseline)))_D
 *   of the smoothed states, low-passed by the same zero-phase Gaussian;
 * - the injected change projected down, A_D(t) = (C_b^n Δb(t))_D, low-passed
 *   likewise (Ã_D): what the product would show if all of it went there.
 * A bias error +A on the down-pointing accelerometer makes the sensed
 * specific force A larger; the filter explains it either as b̂ = +A or as
 * δĝ_D = −A. The fractions are least-squares gains over the product epochs
 * of the line, with an intercept:
 * ```
 * −Δg_D(t) ≈ c_g + f_g·Ã_D(t),    Δb̂_D(t) ≈ c_b + f_b·Ã_D(t)
 * f_g = Σ(−Δg_D − mean)(Ã_D − mean) / Σ(Ã_D − mean)²    (f_b likewise)
 * ```
 * f_g is the share of the change in the gravity product, f_b in the bias
 * estimate; their sum is near 1 (the GNSS-constrained navigation errors
 * take the rest). The intercepts c take what is constant on the line: the
 * smoother spreads part of a lasting change over the whole flight (the
 * bias random walk), which shows in b̂ and δĝ alike before the change, and
 * the product's tie to the pre-flight reference shifts its level — a datum
 * error of the line, not a share of the change on it.
 *
 * ## The changes
 * On each selected line (FlownLine of the simulated path), separately:
 * - step: Δb = A·axis from the middle of the line on, to the end of the
 *   flight (a bias jump that stays);
 * - ramp: Δb rising linearly from 0 at the line's start to A at its end,
 *   then staying at A.
 * A defaults to 1 mGal (10⁻⁵ m/s²) on the body z (down) accelerometer.
 */
#pragma once

#include <Eigen/Core>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/processing/processing_config.hpp"
#include "engine/simulation/scenario.hpp"

namespace strapgrav {

/// Kind of an injected bias change.
enum class BiasChangeKind {
  kStep,  ///< jump by A at the middle of the line, staying
  kRamp,  ///< 0 at the line's start to A at its end, staying
};

/// "step" or "ramp".
[[nodiscard]] std::string_view bias_change_kind_name(BiasChangeKind k);

/// Parses "step" or "ramp"; throws std::invalid_argument otherwise.
[[nodiscard]] BiasChangeKind parse_bias_change_kind(std::string_view text);

/**
 * @brief What the study injects.
 */
struct BiasChangeStudyConfig {
  /// Default size of the change, mGal.
  static constexpr double kDefaultAmplitude_mgal = 1.0;

  /// Size A of the change (step height, final value of the ramp), mGal.
  double amplitude_mgal = kDefaultAmplitude_mgal;
  /// Accelerometer axis changed, body FRD (normalised; default z, down).
  Eigen::Vector3d axis_b = Eigen::Vector3d::UnitZ();
  /// Lines to inject on, by id ("L2", "T1"); empty: every flown line.
  std::vector<std::string> lines;
  /// Kinds of change, each on every selected line.
  std::vector<BiasChangeKind> kinds{BiasChangeKind::kStep, BiasChangeKind::kRamp};

  /// Throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/// A time series of the response on one line (product epochs), mGal.
struct BiasChangeSeries {
  std::vector<double> time_s;      ///< GPS s
  std::vector<double> injected;    ///< Ã_D: the low-passed injected change projected down
  std::vector<double> in_gravity;  ///< −Δg_D of the product
  std::vector<double> in_bias;     ///< Δb̂_D, low-passed
};

/// The response to one injected change.
struct BiasChangeCase {
  std::string line;                            ///< line id
  BiasChangeKind kind = BiasChangeKind::kStep; ///< kind of change
  double line_start_s = 0.0;                   ///< GPS s
  double line_end_s = 0.0;                     ///< GPS s
  double change_start_s = 0.0;                 ///< start of the change, GPS s
  double change_end_s = 0.0;                   ///< full value reached, GPS s
  double gravity_fraction = 0.0;               ///< share in the gravity product
  double bias_fraction = 0.0;                  ///< share in the bias estimate
  double gravity_offset_mgal = 0.0;            ///< intercept c_g of the gravity fit, mGal
  double bias_offset_mgal = 0.0;               ///< intercept c_b of the bias fit, mGal
  double final_in_gravity_mgal = 0.0;          ///< −Δg_D at the line's end, mGal
  double final_in_bias_mgal = 0.0;             ///< Δb̂_D at the line's end, mGal
  BiasChangeSeries series;                     ///< the response on the line
};

/// The whole study.
struct BiasChangeStudyResult {
  std::string scenario_name;            ///< the scenario's name
  BiasChangeStudyConfig config;         ///< what was injected
  double filter_length_s = 0.0;         ///< product filter length L
  std::vector<BiasChangeCase> cases;    ///< line × kind
  /// Mean gravity fraction of the steps (NaN without steps).
  double mean_step_gravity_fraction = 0.0;
  /// Mean gravity fraction of the ramps (NaN without ramps).
  double mean_ramp_gravity_fraction = 0.0;
};

/// Progress callback: fraction of the whole study done.
using StudyProgress = std::function<void(double fraction)>;

/**
 * @brief Runs the study: simulates the scenario, processes the baseline and
 *        one run per line and kind.
 * @param processing the processing config; nullptr: the simulation's
 *        matching config (processing_config_for(): lever arm, IMU profile,
 *        parking-position references)
 * @param progress   may be empty
 * @throws InputError on a scenario or line the study cannot use
 */
[[nodiscard]] BiasChangeStudyResult run_bias_change_study(const Scenario& scenario,
                                                          const BiasChangeStudyConfig& config,
                                                          const ProcessingConfig* processing = nullptr,
                                                          const StudyProgress& progress = {});

/// The result as JSON (cases with fractions and series).
[[nodiscard]] nlohmann::json to_json(const BiasChangeStudyResult& r);

/// A Markdown table of the cases and the mean fractions.
[[nodiscard]] std::string bias_change_markdown(const BiasChangeStudyResult& r);

/**
 * @brief An SVG plot: one panel per kind (the first line's case), the
 *        low-passed injected change and what went into the gravity product
 *        and into the bias estimate (their constant levels c removed), mGal,
 *        against time since the line start.
 */
[[nodiscard]] std::string bias_change_svg(const BiasChangeStudyResult& r);

}  // namespace strapgrav
