// The streamed body of GET /v1/campaigns/{cid}/products (see campaign_products_stream.hpp).
#include "api/campaign_products_stream.hpp"

#include <algorithm>

#include "db/results.hpp"
#include "engine/campaign/crossover_files.hpp"
#include "engine/formats/gravity_csv.hpp"
#include "engine/formats/product_geojson.hpp"
#include "engine/formats/product_metadata.hpp"
#include "engine/formats/product_xyz.hpp"

namespace strapgrav::api {

namespace {

using nlohmann::json;

/// Free text (names) on one comment line: line breaks become blanks.
std::string one_line(std::string s) {
  std::replace_if(s.begin(), s.end(), [](char ch) { return ch == '\n' || ch == '\r'; }, ' ');
  return s;
}

class CampaignProductsBody final : public BodySource {
 public:
  CampaignProductsBody(db::Pool& pool, CampaignProducts what) : pool_(pool), what_(std::move(what)) {}

  bool next(std::string& out) override {
    if (!started_) {
      started_ = true;
      head(out);
      return true;
    }
    // One flight per call: its rows, adjusted when asked, in the format.
    while (next_flight_ < what_.flights.size()) {
      const detail::CampaignFlight& f = what_.flights[next_flight_++];
      if (!f.job) continue;
      flight(f, out);
      return true;
    }
    tail(out);
    return false;
  }

 private:
  db::Pool& pool_;
  CampaignProducts what_;
  bool started_ = false;
  std::size_t next_flight_ = 0;
  bool first_feature_ = true;
  json flight_metadata_ = json::array();  // geojson: each flight's "strapgrav" member

  /// The route that describes the adjustment (the product's metadata names it).
  std::string adjustment_source() const {
    return "GET /v1/campaigns/" + std::to_string(what_.campaign_id) + "/crossovers?model=" +
           to_string(what_.adjustment->options.model);
  }

  /// A flight's product metadata: the job's product.json (unknown for a
  /// result set stored before the service kept it), with the adjustment
  /// recorded when applied.
  ProductMetadata metadata(std::int64_t job) const {
    ProductMetadata m;
    std::optional<std::string> doc;
    {
      auto c = pool_.acquire();
      doc = db::product_document(*c, job);
    }
    if (doc) m = product_metadata_from_json(json::parse(*doc), "job " + std::to_string(job) + " product.json");
    if (!what_.adjustment) return m;
    m = adjusted_product_metadata(m, *what_.adjustment);
    m.adjustment->file = adjustment_source();
    return m;
  }

  std::string adjustment_text() const {
    if (!what_.adjustment) return "none (the products as processed)";
    const AdjustmentOptions& o = what_.adjustment->options;
    return "crossover adjustment, model " + to_string(o.model) + ", datum " + (o.datum.empty() ? "mean" : o.datum) +
           ", per " + (o.unit == AdjustmentUnit::kLine ? "line" : "flight") + " (" + adjustment_source() + ")";
  }

  void head(std::string& out) const {
    if (what_.format == "csv") {
      for (const std::string& c : gravity_csv_header()) out.append(c).append(",");
      out.append("flight\n");
    } else if (what_.format == "xyz") {
      out.append("/ strapgrav campaign gravity product: Geosoft XYZ line data\n");
      out.append("/ campaign: ").append(std::to_string(what_.campaign_id)).append(" ").append(one_line(what_.campaign_name));
      out.append("\n/ adjustment: ").append(adjustment_text()).append("\n");
      out.append("/ flights: each flight's lines follow its //flight (the flight id) and //date statements; "
                 "line ids repeat across flights\n");
      for (const detail::CampaignFlight& f : what_.flights)
        if (!f.job) out.append("/ skipped: flight ").append(std::to_string(f.flight.id)).append(" (no successful job)\n");
      out.append(xyz_conventions_comments());
      out.append(xyz_column_names_comment());
    } else {
      out.append("{\"type\":\"FeatureCollection\",\"features\":[");
    }
  }

  void flight(const detail::CampaignFlight& f, std::string& out) {
    std::vector<ProductRow> rows = detail::job_product_rows(pool_, *f.job);
    const std::string name = detail::crossover_flight_name(f.flight);
    if (what_.adjustment) rows = adjusted_product(name, std::move(rows), *what_.adjustment);
    if (what_.format == "csv") {
      out.reserve(rows.size() * 120);
      for (const ProductRow& r : rows) {
        append_gravity_csv_row(out, r);
        out.append(",").append(name).append("\n");
      }
    } else if (what_.format == "xyz") {
      std::string date = f.flight.date;
      std::replace(date.begin(), date.end(), '-', '/');
      out.append("//flight ").append(name).append("\n//date ").append(date).append("\n");
      out.append("/ flight ").append(name).append(": ").append(one_line(f.flight.name));
      out.append(", job ").append(std::to_string(*f.job)).append("\n");
      out.append(xyz_metadata_comments(metadata(*f.job)));
      out.append("/ rows off the lines left out: ").append(std::to_string(xyz_rows_off_lines(rows))).append("\n");
      out.append(xyz_column_names_comment());
      append_xyz_sections(out, rows);
    } else {
      geojson_flight(f, name, rows, out);
    }
  }

  void geojson_flight(const detail::CampaignFlight& f, const std::string& name, const std::vector<ProductRow>& rows,
                      std::string& out) {
    // lines.json's statistics describe the product as processed; an
    // adjusted product's are computed from its rows (product_geojson.hpp).
    json lines = nullptr;
    if (!what_.adjustment) {
      auto c = pool_.acquire();
      if (auto doc = db::lines_document(*c, *f.job)) lines = json::parse(*doc, nullptr, false);
      if (lines.is_discarded()) lines = nullptr;
    }
    json collection = product_geojson(rows, metadata(*f.job), name, lines);
    for (const json& feature : collection["features"]) {
      if (!first_feature_) out += ',';
      first_feature_ = false;
      out += json_text(feature);
    }
    json meta = std::move(collection["strapgrav"]);
    meta["flight_id"] = f.flight.id;
    meta["name"] = f.flight.name;
    meta["date"] = f.flight.date;
    meta["job_id"] = *f.job;
    flight_metadata_.push_back(std::move(meta));
  }

  void tail(std::string& out) const {
    if (what_.format != "geojson") return;
    json skipped = json::array();
    for (const detail::CampaignFlight& f : what_.flights)
      if (!f.job) skipped.push_back({{"flight_id", f.flight.id}, {"name", f.flight.name}, {"reason", "no successful job"}});
    const json member = {{"campaign_id", what_.campaign_id},
                         {"campaign", what_.campaign_name},
                         {"adjusted", what_.adjustment.has_value()},
                         {"adjustment", what_.adjustment ? json(adjustment_text()) : json(nullptr)},
                         {"flights", flight_metadata_},
                         {"skipped", skipped}};
    out.append("],\"strapgrav\":").append(json_text(member)).append("}");
  }
};

}  // namespace

std::shared_ptr<BodySource> campaign_products_body(db::Pool& pool, CampaignProducts what) {
  return std::make_shared<CampaignProductsBody>(pool, std::move(what));
}

}  // namespace strapgrav::api
