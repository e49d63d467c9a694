// Routes of a campaign's products as a whole: its crossovers with their
// adjustment, and every flight's product (raw or adjusted), each from the
// flight's latest successful job (DESIGN.md "Crossovers and campaign
// adjustment", "Service").
#include "api/service.hpp"

#include "api/campaign_products_stream.hpp"
#include "api/detail/campaign_products.hpp"
#include "api/detail/route_helpers.hpp"
#include "engine/campaign/crossover_files.hpp"

namespace strapgrav::api {

using nlohmann::json;
using namespace detail;

namespace {

/// The campaign (visible to the caller, else 404, as /closures) and its flights.
std::pair<db::Campaign, std::vector<CampaignFlight>> campaign_and_flights(db::Pool& pool, const Request& r) {
  auto c = pool.acquire();
  db::Campaign k = campaign_for(*c, r, "cid");
  return {k, campaign_flights(*c, k.id)};
}

/// GET /v1/campaigns/{cid}/crossovers[?model=bias|bias-drift].
Response crossovers(db::Pool& pool, Request& r) {
  auto [k, flights] = campaign_and_flights(pool, r);
  const AdjustmentModel model = model_param(r);
  const CampaignCrossovers x = crossovers_of(pool, flights, model);
  json columns = crossover_columns();
  return ok({{"campaign_id", k.id},
             {"model", to_string(model)},
             {"flights", campaign_flights_json(flights)},
             {"lines", x.lines.size()},
             {"columns", columns},
             {"crossovers", crossover_rows_json(x)},
             {"adjustment", adjustment_json(x.adjustment)}});
}

/// GET /v1/campaigns/{cid}/products?format=csv|xyz|geojson[&adjusted=true][&model=…].
Response products(db::Pool& pool, Request& r) {
  // Every parameter is checked before anything is computed or streamed.
  const std::string format = products_format_param(r);
  const bool adjusted = adjusted_param(r);
  const AdjustmentModel model = model_param(r);
  auto [k, flights] = campaign_and_flights(pool, r);
  CampaignProducts what;
  what.campaign_id = k.id;
  what.campaign_name = k.name;
  what.format = format;
  // The adjustment needs every flight's lines first (it is a campaign-wide
  // least-squares solution); the rows are then read again flight by flight.
  if (adjusted) what.adjustment = crossovers_of(pool, flights, model).adjustment;
  what.flights = std::move(flights);
  Response out;
  out.content_type = format == "csv" ? "text/csv" : format == "xyz" ? "text/plain" : "application/geo+json";
  out.stream = campaign_products_body(pool, std::move(what));
  return out;
}

}  // namespace

void Service::add_campaign_product_routes() {
  db::Pool& pool = pool_;

  router_.add({"GET", "/v1/campaigns/{cid}/crossovers", Access::Read, BodyKind::None,
               "crossovers of the campaign's lines and their adjustment (?model=bias|bias-drift)",
               [&pool](Request& r) { return crossovers(pool, r); },
               {}});
  router_.add({"GET", "/v1/campaigns/{cid}/products", Access::Read, BodyKind::None,
               "every flight's product, streamed (?format=csv|xyz|geojson&adjusted=true)",
               [&pool](Request& r) { return products(pool, r); },
               {}});
}

}  // namespace strapgrav::api
