#include "api/detail/route_helpers.hpp"

#include "engine/formats/json_reader.hpp"

namespace strapgrav::api::detail {

using nlohmann::json;

std::int64_t id_param(const Request& r, const std::string& name, const std::string& what) {
  auto it = r.params.find(name);
  const std::string v = it == r.params.end() ? "" : it->second;
  std::int64_t id = 0;
  bool ok = !v.empty() && v.size() <= 18;
  for (char ch : v) ok = ok && ch >= '0' && ch <= '9';
  if (ok) id = std::stoll(v);
  if (!ok || id <= 0) throw ApiError(404, "not_found", "no " + what + " " + v);
  return id;
}

json parse_body(const Request& r) {
  if (r.body.empty()) throw ApiError(400, "bad_request", "body: a JSON object is required", "body");
  json j;
  try {
    j = parse_json_text(r.body, "body");
  } catch (const InputError& e) {
    // A syntax error spoils the whole body; a duplicate key, a NUL or a
    // number out of range names its field (engine/formats/json_text.hpp).
    throw ApiError(400, "bad_request", e.what(), e.field().empty() ? "body" : e.field());
  }
  if (!j.is_object()) throw ApiError(400, "bad_request", "body: expected a JSON object", "body");
  return j;
}

std::string limited_name(const std::string& field, std::string value) {
  if (value.size() > kMaxNameBytes)
    throw ApiError(400, "bad_request",
                   field + ": longer than " + std::to_string(kMaxNameBytes) + " bytes (got " +
                       std::to_string(value.size()) + ")",
                   field);
  return value;
}

bool visible(const Principal& p, const std::string& org) { return p.admin() || p.org == org; }

db::Campaign campaign_for(db::Connection& c, const Request& r, const std::string& param) {
  std::int64_t id = id_param(r, param, "campaign");
  auto k = db::get_campaign(c, id);
  if (!k || !visible(r.principal, k->org))
    throw ApiError(404, "not_found", "no campaign " + std::to_string(id));
  return *k;
}

db::Flight flight_for(db::Connection& c, const Request& r) {
  std::int64_t id = id_param(r, "fid", "flight");
  auto f = db::get_flight(c, id);
  if (!f || !visible(r.principal, f->org))
    throw ApiError(404, "not_found", "no flight " + std::to_string(id));
  return *f;
}

db::JobStatus job_for(db::JobQueue& q, const Request& r) {
  std::int64_t id = id_param(r, "jid", "job");
  auto s = q.status(id);
  if (!s || !visible(r.principal, s->org))
    throw ApiError(404, "not_found", "no job " + std::to_string(id));
  return *s;
}

Response created(const json& j) { return json_response(201, json_text(j)); }
Response ok(const json& j) { return json_response(200, json_text(j)); }

}  // namespace strapgrav::api::detail
