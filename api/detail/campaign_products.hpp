/**
 * @file campaign_products.hpp
 * @brief What the campaign product routes share (`GET
 *        /v1/campaigns/{cid}/crossovers` and `…/products`): each flight of a
 *        campaign with its latest successful job, that job's product rows
 *        read from PostgreSQL page by page, the crossover pipeline of the
 *        engine (engine/campaign/campaign_crossovers) over them, and the
 *        query parameters `model`, `format` and `adjusted`.
 *
 * In the crossovers and the adjustment a flight is named by its id (the
 * decimal text of flights.id), as the command line names it by its product
 * directory: names are free text and need not be unique, ids are.
 */
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/types.hpp"
#include "db/catalog.hpp"
#include "db/pool.hpp"
#include "engine/campaign/campaign_crossovers.hpp"
#include "engine/formats/gravity_csv.hpp"

namespace strapgrav::api::detail {

/// A flight of a campaign and the job its product comes from.
struct CampaignFlight {
  db::Flight flight;                ///< the flight
  std::optional<std::int64_t> job;  ///< its latest successful job (none: skipped)
};

/// The flights of a campaign (by date), each with its latest successful job.
[[nodiscard]] std::vector<CampaignFlight> campaign_flights(db::Connection& c, std::int64_t campaign_id);

/// The name of a flight in the crossovers and the adjustment: its id as text.
[[nodiscard]] std::string crossover_flight_name(const db::Flight& f);

/**
 * @brief The gravity rows of a job as the engine's product rows (NULL:
 *        NaN, the empty line id of gravity.csv), read `page_rows` at a time
 *        with a connection borrowed per page.
 */
[[nodiscard]] std::vector<ProductRow> job_product_rows(db::Pool& pool, std::int64_t job_id, int page_rows = 4000);

/// `?model=bias|bias-drift` (default bias); ApiError 400 naming "model" otherwise.
[[nodiscard]] AdjustmentModel model_param(const Request& r);
/// `?adjusted=true|false` (default false); ApiError 400 naming "adjusted" otherwise.
[[nodiscard]] bool adjusted_param(const Request& r);
/// `?format=csv|xyz|geojson` (default csv); ApiError 400 naming "format" otherwise.
[[nodiscard]] std::string products_format_param(const Request& r);

/**
 * @brief The crossovers of the flights that have a job and their adjustment
 *        (per line, mean datum, the CLI's defaults otherwise), one flight's
 *        rows in memory at a time.
 */
[[nodiscard]] CampaignCrossovers crossovers_of(db::Pool& pool, const std::vector<CampaignFlight>& flights,
                                               AdjustmentModel model);

/**
 * @brief The flights as the routes list them: `{"flight_id","flight"
 *        (the crossover name),"name","date","job_id","skipped","reason"}`.
 */
[[nodiscard]] nlohmann::json campaign_flights_json(const std::vector<CampaignFlight>& flights);

}  // namespace strapgrav::api::detail
