// Routes of campaigns and their flights.
#include "api/service.hpp"

#include "api/detail/resource_json.hpp"
#include "api/detail/route_helpers.hpp"
#include "db/catalog.hpp"
#include "engine/formats/gnss_columns.hpp"
#include "engine/formats/json_reader.hpp"

namespace strapgrav::api {

using nlohmann::json;
using namespace detail;

namespace {

/// Checks a flight date: a valid calendar day YYYY-MM-DD from 1900 on (InputError naming "date").
void check_date(const std::string& d) {
  auto digits = [&](std::size_t a, std::size_t n) {
    for (std::size_t i = a; i < a + n; ++i)
      if (i >= d.size() || d[i] < '0' || d[i] > '9') return false;
    return true;
  };
  bool ok = d.size() == 10 && digits(0, 4) && d[4] == '-' && digits(5, 2) && d[7] == '-' &&
            digits(8, 2);
  if (ok) {
    const int y = std::stoi(d.substr(0, 4));
    const int m = std::stoi(d.substr(5, 2));
    const int day = std::stoi(d.substr(8, 2));
    static const int days[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
    ok = y >= 1900 && m >= 1 && m <= 12 && day >= 1 &&
         day <= days[m - 1] + (m == 2 && leap ? 1 : 0);
  }
  if (!ok) throw InputError("date", "expected YYYY-MM-DD, got '" + d + "'");
}

}  // namespace

void Service::add_campaign_routes() {
  db::Pool& pool = pool_;

  router_.add({"POST", "/v1/campaigns", Access::Write, BodyKind::Json, "create a campaign",
               [&pool](Request& r) {
                 json j = parse_body(r);
                 JsonObject o(j, "");
                 db::Campaign k;
                 k.org = r.principal.org;
                 k.name = limited_name("name", o.string("name"));
                 if (k.name.empty()) o.fail("name", "must not be empty");
                 JsonObject imu = o.object("imu");
                 k.imu_model = limited_name("imu.model", imu.string("model"));
                 k.imu_serial = limited_name("imu.serial", imu.string("serial"));
                 imu.finish();
                 auto la = o.numbers("lever_arm_m", 3);
                 for (std::size_t i = 0; i < 3; ++i) k.lever_arm_m[i] = la[i];
                 o.finish();
                 auto c = pool.acquire();
                 return created({{"id", db::create_campaign(*c, k)}});
               },
               {}});
  router_.add({"GET", "/v1/campaigns", Access::Read, BodyKind::None,
               "list the campaigns of the caller's organization",
               [&pool](Request& r) {
                 auto c = pool.acquire();
                 json arr = json::array();
                 auto org = r.principal.admin() ? std::optional<std::string>() : r.principal.org;
                 for (const auto& k : db::list_campaigns(*c, org)) arr.push_back(campaign_json(k));
                 return ok({{"campaigns", arr}});
               },
               {}});
  router_.add({"GET", "/v1/campaigns/{cid}", Access::Read, BodyKind::None, "a campaign",
               [&pool](Request& r) {
                 auto c = pool.acquire();
                 return ok(campaign_json(campaign_for(*c, r, "cid")));
               },
               {}});
}

void Service::add_flight_routes() {
  db::Pool& pool = pool_;

  router_.add({"POST", "/v1/campaigns/{cid}/flights", Access::Write, BodyKind::Json,
               "create a flight",
               [&pool](Request& r) {
                 auto c = pool.acquire();
                 db::Campaign k = campaign_for(*c, r, "cid");
                 json j = parse_body(r);
                 JsonObject o(j, "");
                 db::Flight f;
                 f.campaign_id = k.id;
                 f.name = limited_name("name", o.string("name"));
                 if (f.name.empty()) o.fail("name", "must not be empty");
                 f.date = o.string("date");
                 check_date(f.date);
                 // Optional: the relative closure needs no reference (issue 13, item 8).
                 json refs = json::array();
                 if (o.has("reference")) {
                   for (JsonObject& ref : o.objects("reference")) {
                     json x = {{"lat_deg", ref.number("lat_deg", -90.0, 90.0)},
                               {"lon_deg", ref.number("lon_deg", -180.0, 360.0)},
                               {"h_m", ref.number("h_m", -1000.0, 20000.0)}};
                     bool g = ref.has("g_mgal"), dg = ref.has("dg_mgal");
                     if (g == dg) ref.fail("g_mgal", "give exactly one of g_mgal and dg_mgal");
                     if (g) x["g_mgal"] = ref.number("g_mgal", 9.7e5, 9.9e5);
                     if (dg) x["dg_mgal"] = ref.number("dg_mgal", -1000.0, 1000.0);
                     // The horizontal disturbance the processing config carries
                     // (engine/processing/processing_config.cpp: the same range).
                     for (const char* h : {"dgn_mgal", "dge_mgal"})
                       if (ref.has(h)) x[h] = ref.number(h, -2000.0, 2000.0);
                     ref.finish();
                     refs.push_back(x);
                   }
                 }
                 // Optional: how the flight's GNSS CSV export names its columns
                 // (its upload is validated, and its jobs read it, with it).
                 if (o.has("gnss")) {
                   JsonObject g = o.object("gnss");
                   const GnssCsvLayout layout = gnss_csv_layout_from_json(g);
                   g.finish();
                   json format = json::object();
                   add_to_json(layout, format);
                   f.gnss_format_json = format.dump();
                 }
                 o.finish();
                 f.reference_json = refs.dump();
                 return created({{"id", db::create_flight(*c, f)}});
               },
               {}});
  router_.add({"GET", "/v1/campaigns/{cid}/flights", Access::Read, BodyKind::None,
               "list the flights of a campaign",
               [&pool](Request& r) {
                 auto c = pool.acquire();
                 db::Campaign k = campaign_for(*c, r, "cid");
                 json arr = json::array();
                 for (const auto& f : db::list_flights(*c, k.id)) arr.push_back(flight_json(*c, f));
                 return ok({{"flights", arr}});
               },
               {}});
  router_.add({"GET", "/v1/flights/{fid}", Access::Read, BodyKind::None,
               "a flight with its uploads and latest result",
               [&pool](Request& r) {
                 auto c = pool.acquire();
                 return ok(flight_json(*c, flight_for(*c, r)));
               },
               {}});
}

}  // namespace strapgrav::api
