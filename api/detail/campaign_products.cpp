// What the campaign product routes share (see campaign_products.hpp).
#include "api/detail/campaign_products.hpp"

#include <cmath>
#include <limits>

#include "db/results.hpp"
#include "engine/campaign/crossover_files.hpp"

namespace strapgrav::api::detail {

using nlohmann::json;

namespace {

/// The query parameter `name`, or `fallback` when absent.
std::string query_or(const Request& r, const std::string& name, const std::string& fallback) {
  auto it = r.query.find(name);
  return it == r.query.end() ? fallback : it->second;
}

double real_or_nan(const db::Result& page, int i, int k) {
  return page.is_null(i, k) ? std::numeric_limits<double>::quiet_NaN() : page.real(i, k);
}

}  // namespace

std::vector<CampaignFlight> campaign_flights(db::Connection& c, std::int64_t campaign_id) {
  std::vector<CampaignFlight> out;
  for (db::Flight& f : db::list_flights(c, campaign_id)) {
    auto job = db::latest_result_job(c, f.id);
    out.push_back({std::move(f), job});
  }
  return out;
}

std::string crossover_flight_name(const db::Flight& f) { return std::to_string(f.id); }

std::vector<ProductRow> job_product_rows(db::Pool& pool, std::int64_t job_id, int page_rows) {
  // Column 0 is idx, then db::gravity_columns(): time_s, lat_deg, lon_deg,
  // h_m, line, dgn, dge, dgd, sdgn, sdge, sdgd.
  std::vector<ProductRow> rows;
  long last_idx = -1;
  for (;;) {
    db::Result page = [&] {
      auto c = pool.acquire();
      return db::gravity_page(*c, job_id, last_idx, page_rows);
    }();
    const int n = page.rows();
    for (int i = 0; i < n; ++i) {
      ProductRow r;
      r.time_s = page.real(i, 1);
      r.lat_deg = real_or_nan(page, i, 2);
      r.lon_deg = real_or_nan(page, i, 3);
      r.h_m = real_or_nan(page, i, 4);
      r.line = page.is_null(i, 5) ? std::string() : page.text(i, 5);
      for (int k = 0; k < 3; ++k) {
        r.dg_mgal[k] = real_or_nan(page, i, 6 + k);
        r.sdg_mgal[k] = real_or_nan(page, i, 9 + k);
      }
      rows.push_back(std::move(r));
    }
    if (n > 0) last_idx = static_cast<long>(page.int64(n - 1, 0));
    if (n < page_rows) return rows;
  }
}

AdjustmentModel model_param(const Request& r) {
  const std::string v = query_or(r, "model", "bias");
  if (v == "bias") return AdjustmentModel::kBias;
  if (v == "bias-drift") return AdjustmentModel::kBiasDrift;
  throw ApiError(400, "bad_request", "model: expected bias or bias-drift, got '" + v + "'", "model");
}

bool adjusted_param(const Request& r) {
  const std::string v = query_or(r, "adjusted", "false");
  if (v == "true") return true;
  if (v == "false") return false;
  throw ApiError(400, "bad_request", "adjusted: expected true or false, got '" + v + "'", "adjusted");
}

std::string products_format_param(const Request& r) {
  const std::string v = query_or(r, "format", "csv");
  if (v == "csv" || v == "xyz" || v == "geojson") return v;
  throw ApiError(400, "bad_request", "format: expected csv, xyz or geojson, got '" + v + "'", "format");
}

CampaignCrossovers crossovers_of(db::Pool& pool, const std::vector<CampaignFlight>& flights, AdjustmentModel model) {
  CampaignCrossoverOptions o;
  o.adjustment.model = model;
  CampaignCrossoverBuilder builder(o);
  for (const CampaignFlight& f : flights)
    if (f.job) builder.add_flight(crossover_flight_name(f.flight), job_product_rows(pool, *f.job), "flight");
  return std::move(builder).finish();
}

json campaign_flights_json(const std::vector<CampaignFlight>& flights) {
  json arr = json::array();
  for (const CampaignFlight& f : flights)
    arr.push_back({{"flight_id", f.flight.id},
                   {"flight", crossover_flight_name(f.flight)},
                   {"name", f.flight.name},
                   {"date", f.flight.date},
                   {"job_id", f.job ? json(*f.job) : json(nullptr)},
                   {"skipped", !f.job},
                   {"reason", f.job ? json(nullptr) : json("no successful job")}});
  return arr;
}

}  // namespace strapgrav::api::detail
