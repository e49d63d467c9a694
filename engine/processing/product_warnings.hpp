/**
 * @file product_warnings.hpp
 * @brief The checks of a finished product against its own stated σ
 *        (issue 13, defect 9: numbers that never mislead):
 *
 * - **closure beyond σ** (warning "closure_exceeds_sigma"): the error of
 *   closure is the change of the held vertical estimate between the pre- and
 *   post-flight parks, so the product's model says what it may be: the
 *   unseen bias change at the post-flight park (held_bias_variance.hpp:
 *   random walk and the profile's thermal drift, both without the drift
 *   correction) and the noise of the two static estimates, in quadrature.
 *   |closure| = |drift·duration| above kClosureSigmaFactor times that means
 *   an error the σ does not hold (an unmodelled bias drift, a wrong
 *   reference, a thermal model that does not fit): the warning gives the
 *   figures. The drift is the closure over the duration, so one test covers
 *   both.
 * - **thermal drift dominates σ** ("sigma_dominated_by_thermal_drift"): the
 *   stated vertical σ is honest but mostly the uncalibrated thermal drift of
 *   the z accelerometer, which no in-flight measurement separates from δg_D;
 *   a thermal calibration (or the drift correction) is what removes it.
 * - **absurd estimate** (refusal, check_product_bounds): |δg| beyond
 *   kPhysicalBound_mgal anywhere in the airborne product is no gravity
 *   disturbance the Earth has (the largest are a few hundred mGal); the run
 *   is refused with the figure instead of writing it.
 */
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/processing/gravity_product.hpp"
#include "engine/processing/processing_config.hpp"

namespace strapgrav {

/// k of the closure test: |closure| > k·σ_closure warns (3: p ≈ 0.003 for a Gaussian error).
inline constexpr double kClosureSigmaFactor = 3.0;
/// The thermal-drift notice: its RMS share of the vertical σ on the product above this, mGal.
inline constexpr double kThermalSigmaNotice_mgal = 1.0;
/// Largest |δg| component a product may hold, mGal (references are bounded alike, processing_config.cpp).
inline constexpr double kPhysicalBound_mgal = 2000.0;

/// One warning: a stable code, a sentence with the figures, the figures.
struct ProductWarning {
  std::string code;       ///< e.g. "closure_exceeds_sigma"
  std::string message;    ///< human sentence with the numbers
  nlohmann::json figures; ///< the numbers, by name (mGal, mGal/h, h)
};

/// σ of the error of closure the product's model allows, mGal (NaN: no valid closure).
[[nodiscard]] double closure_sigma_mgal(const std::vector<SmoothedEpoch>& epochs,
                                        const std::vector<TimeInterval>& statics, const Closure& closure,
                                        const ProcessingConfig& config);

/**
 * @brief The warnings of a product (empty: nothing to say).
 * @param epochs   the smoothed epochs the product was built from
 */
[[nodiscard]] std::vector<ProductWarning> product_warnings(const std::vector<SmoothedEpoch>& epochs,
                                                           const std::vector<TimeInterval>& statics,
                                                           const GravityProducts& products,
                                                           const ProcessingConfig& config);

/**
 * @brief Refuses an absurd product: any finite |δg| component above
 *        kPhysicalBound_mgal.
 * @throws InputError naming the component, the value and the time
 */
void check_product_bounds(const std::vector<ProductRow>& rows);

/// The warnings as JSON (an array of {code, message, figures}).
[[nodiscard]] nlohmann::json to_json(const std::vector<ProductWarning>& w);

/// One "planned_line_not_flown" warning per line of the crew's plan that no
/// pass covered (lines.plan_min_coverage of it within the tolerances).
[[nodiscard]] std::vector<ProductWarning> line_plan_warnings(const LinePlanOutcome& plan);

}  // namespace strapgrav
