/**
 * @file campaign_products_stream.hpp
 * @brief The body of `GET /v1/campaigns/{cid}/products`: every flight's
 *        product (its latest successful job), raw or with the campaign's
 *        crossover adjustment applied, streamed one flight at a time (one
 *        flight's rows and text in memory, never the campaign's) as
 *
 * - csv: gravity.csv's columns and digits (engine/formats/gravity_csv) and a
 *   trailing column `flight` (the flight id, the crossovers' flight name;
 *   DESIGN.md allows extra trailing columns), one header line;
 * - xyz: Geosoft XYZ line data (engine/formats/product_xyz): a campaign
 *   header, then per flight Geosoft's `//flight ID` and `//date YYYY/MM/DD`
 *   statements, which apply to the lines that follow (line ids repeat
 *   across flights), its metadata comments and its LINE/TIE sections;
 * - geojson: one FeatureCollection with the Features of every flight
 *   (engine/formats/product_geojson; `properties.flight` is the flight id)
 *   and the foreign member `"strapgrav"` (after the features, so that it can
 *   hold what each flight's product contributed): the campaign, the
 *   adjustment and each flight's metadata.
 */
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "api/detail/campaign_products.hpp"
#include "api/types.hpp"
#include "db/pool.hpp"
#include "engine/campaign/crossover_adjustment.hpp"

namespace strapgrav::api {

/// What the products body serves.
struct CampaignProducts {
  std::int64_t campaign_id = 0;                  ///< the campaign
  std::string campaign_name;                     ///< its name (headers)
  std::vector<detail::CampaignFlight> flights;   ///< by date; those without a job are named as skipped
  std::string format = "csv";                    ///< csv | xyz | geojson
  std::optional<AdjustmentResult> adjustment;    ///< applied when set (adjusted=true)
};

/**
 * @brief Makes the streamed body.
 * @param pool database (a connection is borrowed per page of rows only)
 * @param what the campaign, its flights and the format
 */
std::shared_ptr<BodySource> campaign_products_body(db::Pool& pool, CampaignProducts what);

}  // namespace strapgrav::api
