/**
 * @file gravity_product.hpp
 * @brief From the smoother's output to the products of DESIGN.md: the
 *        filtered gravity product (gravity.csv), the survey lines
 *        (lines.json) and the errors of closure (closure.json).
 */
#pragma once

#include <vector>

#include "engine/core/time_interval.hpp"
#include "engine/estimation/lowpass_variance.hpp"
#include "engine/formats/gravity_csv.hpp"
#include "engine/processing/closure.hpp"
#include "engine/processing/line_summary.hpp"
#include "engine/processing/processing_config.hpp"
#include "engine/processing/smoothed_epoch.hpp"

namespace strapgrav {

/// The products of one flight.
struct GravityProducts {
  std::vector<ProductRow> rows;       ///< gravity.csv
  std::vector<LineSummary> lines;     ///< lines.json
  LinePlanOutcome line_plan;          ///< what became of the crew's line plan (lines.json "plan")
  Closure closure;                    ///< closure.json
};

/**
 * @brief The smoothed epochs with the vertical accelerometer bias held at
 *        its pre-flight value: δg_D ← δĝ_D − ((C_b^n b̂)_D − b̄₀), b̄₀ the
 *        mean of (C_b^n b̂)_D over the first static period (the first epoch
 *        without one). The sum the measurements determine is unchanged; the
 *        in-flight split between b_z and δg_D, which only the priors make,
 *        is undone (see ProcessingConfig::hold_vertical_bias).
 */
[[nodiscard]] std::vector<SmoothedEpoch> hold_vertical_bias(const std::vector<SmoothedEpoch>& epochs,
                                                            const std::vector<TimeInterval>& statics);

/**
 * @brief Builds the products: low-passes δg (zero-phase Gaussian of the
 *        config's length, static periods cut out) at the output grid (whole
 *        multiples of 1/output.rate_hz), interpolates the positions, detects
 *        the lines, computes the closure at the first and last static
 *        periods, ties the down component to the pre-flight reference
 *        (tie_to_reference) and, if the config asks, removes the closure
 *        drift linearly in time. With hold_vertical_bias the vertical σ
 *        adds the bias change since the pre-flight period under the
 *        filter's random-walk bias model (a Brownian bridge between the two
 *        periods when the drift correction is on).
 * @param epochs  smoothed epochs in time order (any spacing)
 * @param statics parked periods
 * @param lowpassed_sigma σ of the low-passed product from the smoother's
 *        cross-covariances (lowpass_variance.hpp); empty: the conservative
 *        low-pass of σ (full correlation within the kernel)
 */
[[nodiscard]] GravityProducts build_products(const std::vector<SmoothedEpoch>& epochs,
                                             const std::vector<TimeInterval>& statics,
                                             const ProcessingConfig& config,
                                             const std::vector<LowpassSigmaSample>& lowpassed_sigma = {});

}  // namespace strapgrav
