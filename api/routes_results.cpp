// Routes of results: the gravity product (streamed), closure.json,
// lines.json and the quality report (report.html) of a flight, the closure
// table of a campaign.
#include "api/service.hpp"

#include "api/detail/route_helpers.hpp"
#include "api/gravity_stream.hpp"
#include "db/catalog.hpp"
#include "db/results.hpp"

namespace strapgrav::api {

using nlohmann::json;
using namespace detail;

namespace {

/// A document (closure.json, lines.json) of the flight's latest successful
/// job; 404 naming what the flight has not got yet.
Response latest_job_document(db::Pool& pool, Request& r,
                             std::optional<std::string> (*fetch)(db::Connection&, std::int64_t), const char* what) {
  auto c = pool.acquire();
  db::Flight f = flight_for(*c, r);
  auto job = db::latest_result_job(*c, f.id);
  auto doc = job ? fetch(*c, *job) : std::nullopt;
  if (!doc) throw ApiError(404, "not_found", "flight " + std::to_string(f.id) + " has no " + what + " yet");
  return json_response(200, *doc);
}

/// The job whose results a request asks for: ?job=J (404 unless J succeeded
/// with results for the flight), else the flight's latest successful job.
std::optional<std::int64_t> requested_job(db::Connection& c, Request& r, const db::Flight& f) {
  std::optional<std::int64_t> job;
  if (auto it = r.query.find("job"); it != r.query.end()) {
    // A given job's product (e.g. with and without calibration side by side).
    Request jr;
    jr.params["jid"] = it->second;
    std::int64_t id = 0;
    try {
      id = id_param(jr, "jid", "job");
    } catch (const ApiError& e) {
      throw ApiError(e.status(), e.code(), e.what(), "job");  // the query parameter is the field
    }
    db::Result ok_job = c.exec(
        "SELECT 1 FROM result_sets r JOIN jobs j ON j.id = r.job_id"
        " WHERE r.job_id = $1 AND r.flight_id = $2 AND j.state = 'succeeded'",
        db::Params().int64(id).int64(f.id));
    if (ok_job.rows() == 0)
      throw ApiError(404, "not_found", "job " + std::to_string(id) + " has no results for flight " + std::to_string(f.id),
                     "job");
    job = id;
  } else {
    job = db::latest_result_job(c, f.id);
  }
  return job;
}

/// GET /v1/flights/{fid}/gravity[?job=J][&format=json|csv]: the product of the
/// latest successful job, or of job J, streamed.
Response gravity_product(db::Pool& pool, Request& r) {
  auto c = pool.acquire();
  db::Flight f = flight_for(*c, r);
  const std::optional<std::int64_t> job = requested_job(*c, r, f);
  if (!job) throw ApiError(404, "not_found", "flight " + std::to_string(f.id) + " has no results yet");
  std::string format = r.query.count("format") ? r.query.at("format") : "json";
  if (format != "json" && format != "csv")
    throw ApiError(400, "bad_request", "format: expected json or csv", "format");
  // Streamed page by page (chunked): the product is never held whole.
  Response out;
  out.content_type = format == "csv" ? "text/csv" : "application/json";
  out.headers.emplace_back("X-Job-Id", std::to_string(*job));
  out.stream = gravity_body(pool, *job, format == "csv" ? GravityFormat::Csv : GravityFormat::Json);
  return out;
}

/// GET /v1/flights/{fid}/report[?job=J]: report.html of the latest
/// successful job, or of job J; 404 when that job kept none.
Response quality_report(db::Pool& pool, Request& r) {
  auto c = pool.acquire();
  db::Flight f = flight_for(*c, r);
  const std::optional<std::int64_t> job = requested_job(*c, r, f);
  auto doc = job ? db::report_html_document(*c, *job) : std::nullopt;
  if (!doc)
    throw ApiError(404, "not_found", "flight " + std::to_string(f.id) + " has no quality report" +
                                         (job ? " for job " + std::to_string(*job) : std::string(" yet")));
  Response out;
  out.content_type = "text/html; charset=utf-8";
  out.body = std::move(*doc);
  out.headers.emplace_back("X-Job-Id", std::to_string(*job));
  // The page needs nothing from anywhere (report_html.hpp); the header says
  // so too, for browsers that meet it outside the file's own meta tag.
  out.headers.emplace_back("Content-Security-Policy", "default-src 'none'; style-src 'unsafe-inline'");
  return out;
}

/// GET /v1/campaigns/{cid}/closures: one row per flight, with and without calibration.
Response closure_table(db::Pool& pool, Request& r) {
  auto c = pool.acquire();
  db::Campaign k = campaign_for(*c, r, "cid");
  auto num = [](const json& d, const char* key) {
    return d.contains(key) && d[key].is_number() ? d[key] : json(nullptr);
  };
  json arr = json::array();
  auto id_or_null = [](const std::optional<std::int64_t>& v) { return v ? json(*v) : json(nullptr); };
  for (const auto& row : db::campaign_closures(*c, k.id)) {
    json plain = row.plain_json ? json::parse(*row.plain_json) : json::object();
    json thermal = row.thermal_json ? json::parse(*row.thermal_json) : json::object();
    // Temperatures and duration are the flight's, whichever job measured them.
    const json& any = row.plain_json ? plain : thermal;
    arr.push_back({{"flight_id", row.flight_id},
                   {"flight", row.flight_name},
                   {"date", row.date},
                   {"day_of_year", row.day_of_year},
                   {"sensor_temp_min_c", num(any, "sensor_temp_min_c")},
                   {"sensor_temp_max_c", num(any, "sensor_temp_max_c")},
                   {"closure_mgal", num(plain, "closure_mgal")},
                   {"closure_thermal_mgal", num(thermal, "closure_mgal")},
                   {"duration_h", num(any, "duration_h")},
                   {"drift_mgal_per_h", num(plain, "drift_mgal_per_h")},
                   {"drift_thermal_mgal_per_h", num(thermal, "drift_mgal_per_h")},
                   {"job_id", id_or_null(row.plain_job)},
                   {"thermal_job_id", id_or_null(row.thermal_job)},
                   {"calibration_id", id_or_null(row.calibration_id)},
                   {"calibration_method", row.calibration_method ? json(*row.calibration_method) : json(nullptr)}});
  }
  return ok({{"campaign_id", k.id}, {"closures", arr}});
}

}  // namespace

void Service::add_result_routes() {
  db::Pool& pool = pool_;

  router_.add({"GET", "/v1/flights/{fid}/gravity", Access::Read, BodyKind::None,
               "the gravity product of the latest successful job (JSON or ?format=csv)",
               [&pool](Request& r) { return gravity_product(pool, r); },
               {}});
  router_.add({"GET", "/v1/flights/{fid}/closure", Access::Read, BodyKind::None,
               "closure.json of the latest successful job",
               [&pool](Request& r) { return latest_job_document(pool, r, db::closure_document, "closure"); },
               {}});
  router_.add({"GET", "/v1/flights/{fid}/lines", Access::Read, BodyKind::None,
               "lines.json of the latest successful job",
               [&pool](Request& r) { return latest_job_document(pool, r, db::lines_document, "lines"); },
               {}});
  router_.add({"GET", "/v1/flights/{fid}/report", Access::Read, BodyKind::None,
               "report.html, the quality report of the latest successful job (or ?job=J)",
               [&pool](Request& r) { return quality_report(pool, r); },
               {}});
  router_.add({"GET", "/v1/campaigns/{cid}/closures", Access::Read, BodyKind::None,
               "closure table of a campaign: one row per flight",
               [&pool](Request& r) { return closure_table(pool, r); },
               {}});
}

}  // namespace strapgrav::api
