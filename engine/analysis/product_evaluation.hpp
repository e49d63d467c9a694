/**
 * @file product_evaluation.hpp
 * @brief Accuracy of a gravity product against a known truth (simulations):
 *        the truth δg is low-passed with the product's own filter, sampled at
 *        the product epochs, and the differences are summarised on the lines.
 */
#pragma once

#include <string>
#include <vector>

#include "engine/core/time_interval.hpp"
#include "engine/formats/gravity_csv.hpp"
#include "engine/formats/series_io.hpp"

namespace strapgrav {

/// Accuracy of the product on the lines.
struct ProductAccuracy {
  std::size_t samples = 0;                                  ///< product epochs on lines compared
  Eigen::Vector3d rms_error_mgal = Eigen::Vector3d::Zero(); ///< RMS of product − truth, N/E/D
  Eigen::Vector3d mean_error_mgal = Eigen::Vector3d::Zero();///< mean of product − truth
  Eigen::Vector3d max_error_mgal = Eigen::Vector3d::Zero(); ///< largest |product − truth|
  Eigen::Vector3d rms_sigma_mgal = Eigen::Vector3d::Zero(); ///< RMS of the reported σ
  Eigen::Vector3d rms_truth_mgal = Eigen::Vector3d::Zero(); ///< RMS of the (filtered) truth signal
};

/**
 * @brief The parked periods of a simulation's truth: runs longer than 30 s
 *        where the speed stays below 1 mm/s (what the product cuts out too).
 */
[[nodiscard]] std::vector<TimeInterval> truth_static_periods(const std::vector<TruthRecord>& truth);

/**
 * @brief Compares product rows on lines (non-empty `line`) with the truth.
 * @param rows      the product (filtered unless raw)
 * @param truth     truth records (time order, any rate ≥ 1 Hz)
 * @param length_s  the product's filter length (0: compare unfiltered)
 * @param statics   parked periods cut from the truth series before filtering,
 *                  as the product does
 */
[[nodiscard]] ProductAccuracy evaluate_product(const std::vector<ProductRow>& rows,
                                               const std::vector<TruthRecord>& truth, double length_s,
                                               const std::vector<TimeInterval>& statics = {});

}  // namespace strapgrav
