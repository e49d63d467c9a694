/**
 * @file crossover_files.hpp
 * @brief What `strapgrav crossovers` writes (DESIGN.md "Crossovers and
 *        campaign adjustment"): crossovers.csv, adjustment.json and the
 *        adjusted products.
 */
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/campaign/crossover_adjustment.hpp"
#include "engine/campaign/crossovers.hpp"
#include "engine/formats/gravity_csv.hpp"
#include "engine/formats/product_metadata.hpp"

namespace strapgrav {

/// The columns of crossovers.csv, in order (`rejected` is an addition: 1 for
/// a crossover the robust rejection left out, else 0).
[[nodiscard]] const std::vector<std::string>& crossover_columns();

/**
 * @brief Writes crossovers.csv: one row per crossover (diff = a − b, before
 *        and after the adjustment).
 */
void write_crossovers_csv(const std::vector<SurveyLine>& lines, const std::vector<Crossover>& crossovers,
                          const AdjustmentResult& adjustment, const std::string& path);

/// adjustment.json: model, datum, counts, RMS before/after (and /√2), the corrections.
[[nodiscard]] nlohmann::json adjustment_json(const AdjustmentResult& adjustment);

/// The name of a model as the command line and adjustment.json spell it.
[[nodiscard]] std::string to_string(AdjustmentModel model);

/// The model named `bias` or `bias-drift`; InputError naming `field` otherwise.
[[nodiscard]] AdjustmentModel adjustment_model_from_string(const std::string& name, const std::string& field);

/**
 * @brief The product of one flight with the adjustment applied: on each row
 *        of a unit (the rows of its line, or every row of its flight) the
 *        correction b + d·(t − t_mid) is subtracted from δg_D and the σ of b
 *        added in quadrature to the row's σ_D. Rows of units without a correction
 *        (not connected) are unchanged.
 */
[[nodiscard]] std::vector<ProductRow> adjusted_product(const std::string& flight, std::vector<ProductRow> rows,
                                                       const AdjustmentResult& adjustment);

/**
 * @brief The product.json of an adjusted product: the source product's
 *        metadata (its software, filter, datum and inputs: what made the
 *        data) with the adjustment recorded — crossover adjustment, its
 *        model, datum and unit, and the adjustment document beside the
 *        product directory (`../adjustment.json`).
 */
[[nodiscard]] ProductMetadata adjusted_product_metadata(ProductMetadata source, const AdjustmentResult& adjustment);

}  // namespace strapgrav
