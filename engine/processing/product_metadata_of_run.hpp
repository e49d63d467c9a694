/**
 * @file product_metadata_of_run.hpp
 * @brief The product.json of a `process` run: formats' ProductMetadata
 *        (product_metadata.hpp, which knows no processing types) filled from
 *        the run, its config and its report.
 */
#pragma once

#include <nlohmann/json.hpp>

#include "engine/formats/product_metadata.hpp"
#include "engine/processing/process.hpp"
#include "engine/processing/processing_config.hpp"

namespace strapgrav {

/**
 * @brief The metadata of the product of one run: the filter of the config
 *        (Gaussian low-pass of filter.length_s, or none for a raw product),
 *        the normal-gravity model of engine/earth, WGS84 datum and the time
 *        base of the run's times, the drift correction as applied (only with
 *        a valid closure), no adjustment, and the software and inputs of the
 *        report (report.json's "software" and "inputs", not hashed again;
 *        unknown when the report has none).
 */
[[nodiscard]] ProductMetadata product_metadata_of_run(const ProcessResult& r, const ProcessingConfig& config,
                                                      const nlohmann::json& report);

}  // namespace strapgrav
