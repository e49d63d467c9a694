#include "api/service.hpp"

#include <cmath>
#include <sstream>

#include "api/crypto.hpp"
#include "api/gravity_stream.hpp"
#include "api/upload_sink.hpp"
#include "db/catalog.hpp"
#include "db/job_queue.hpp"
#include "db/results.hpp"
#include "db/tokens.hpp"
#include "db/uploads.hpp"
#include "engine/formats/json_reader.hpp"

namespace strapgrav::api {

using nlohmann::json;

namespace {

// ------------------------------------------------------------ helpers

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
  json j = parse_json_text(r.body, "body");
  if (!j.is_object()) throw ApiError(400, "bad_request", "body: expected a JSON object", "body");
  return j;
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

json opt(const std::optional<std::string>& v) { return v ? json(*v) : json(nullptr); }

json campaign_json(const db::Campaign& k) {
  return {{"id", k.id},
          {"org", k.org},
          {"name", k.name},
          {"imu", {{"model", k.imu_model}, {"serial", k.imu_serial}}},
          {"lever_arm_m", k.lever_arm_m},
          {"created_at", k.created_at}};
}

json upload_json(const std::optional<db::UploadInfo>& u) {
  if (!u) return nullptr;
  json j = {{"id", u->id}, {"total_bytes", u->total_bytes}, {"received_bytes", u->received_bytes},
            {"updated_at", u->updated_at}};
  if (u->sha256) j["sha256"] = *u->sha256;
  return j;
}

json upload_status(db::Connection& c, std::int64_t flight, const std::string& kind) {
  return {{"kind", kind},
          {"complete", upload_json(db::find_upload(c, flight, kind, "complete"))},
          {"partial", upload_json(db::find_upload(c, flight, kind, "partial"))}};
}

json flight_json(db::Connection& c, const db::Flight& f) {
  json j = {{"id", f.id},
            {"campaign_id", f.campaign_id},
            {"name", f.name},
            {"date", f.date},
            {"reference", json::parse(f.reference_json)},
            {"created_at", f.created_at}};
  j["uploads"] = {{"imu", upload_status(c, f.id, "imu")}, {"gnss", upload_status(c, f.id, "gnss")}};
  auto latest = db::latest_result_job(c, f.id);
  j["latest_result_job_id"] = latest ? json(*latest) : json(nullptr);
  return j;
}

json job_json(const db::JobStatus& s) {
  return {{"job_id", s.id},
          {"flight_id", s.flight_id ? json(*s.flight_id) : json(nullptr)},
          {"kind", s.kind},
          {"state", to_string(s.state)},
          {"progress", s.progress},
          {"stage", s.stage},
          {"error", opt(s.error)},
          {"attempt", s.attempt},
          {"failures", s.failures},
          {"max_attempts", s.max_attempts},
          {"cancel_requested", s.cancel_requested},
          {"created_at", s.created_at},
          {"started_at", opt(s.started_at)},
          {"finished_at", opt(s.finished_at)}};
}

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
  if (!ok) throw InputError("date: expected YYYY-MM-DD, got '" + d + "'");
}

/// The token of an `Authorization: Bearer TOKEN` header; false when there is none.
bool bearer_token(const Request& request, std::string& token) {
  const std::string h = request.header("authorization");
  const std::string scheme = "bearer ";
  if (h.size() <= scheme.size() ||
      !std::equal(scheme.begin(), scheme.end(), h.begin(),
                  [](char a, char b) { return a == std::tolower(static_cast<unsigned char>(b)); }))
    return false;
  token = h.substr(scheme.size());
  while (!token.empty() && token.back() == ' ') token.pop_back();
  return true;
}

Response created(const json& j) { return json_response(201, j.dump()); }
Response ok(const json& j) { return json_response(200, j.dump()); }

std::string field_of(const std::string& message) {
  auto p = message.find(": ");
  return p == std::string::npos ? std::string() : message.substr(0, p);
}

}  // namespace

// ------------------------------------------------------------ tokens

std::string create_token(db::Connection& c, Role role, const std::string& org,
                         const std::string& label) {
  if (org.empty()) throw ApiError(400, "bad_request", "org: must not be empty", "org");
  std::string secret = random_token();
  db::insert_token(c, sha256_hex(secret), to_string(role), org, label);
  return secret;
}

// ------------------------------------------------------------ Service

Service::Service(db::Pool& pool, ServiceOptions options, Validators validators)
    : pool_(pool), opt_(options), validators_(std::move(validators)) {
  build_routes();
}

const Route& Service::route(Request& request) const { return router_.match(request); }

void Service::authorize(const Route& route, Request& request) const {
  if (route.access == Access::Public) return;
  std::string token;
  if (!bearer_token(request, token))
    throw ApiError(401, "unauthorized", "missing bearer token (Authorization: Bearer TOKEN)");
  const std::string hash = sha256_hex(token);
  const auto now = std::chrono::steady_clock::now();
  std::optional<Principal> known = cached_principal(hash, true);
  if (!known) {
    std::optional<db::TokenRecord> t;
    {
      auto c = pool_.acquire();
      t = db::find_token(*c, hash);
    }
    if (!t) {
      std::lock_guard lk(cache_m_);
      token_cache_.erase(hash);
      throw ApiError(401, "unauthorized", "unknown or revoked token");
    }
    auto parsed = parse_role(t->role);
    if (!parsed) throw ApiError(401, "unauthorized", "token has an unknown role");
    known = Principal{t->id, *parsed, t->org};
    std::lock_guard lk(cache_m_);
    if (token_cache_.size() > 10000) token_cache_.clear();
    token_cache_[hash] = {*known, now + std::chrono::milliseconds(static_cast<long>(opt_.token_cache_s * 1000))};
  }
  request.principal = *known;
  const auto role = std::optional<Role>(known->role);
  bool allowed = route.access == Access::Read ||
                 (route.access == Access::Write && *role != Role::Viewer) ||
                 (route.access == Access::Admin && *role == Role::Admin);
  if (!allowed)
    throw ApiError(403, "forbidden",
                   "role " + to_string(*role) + " may not " + route.method + " " + route.pattern);
}

namespace {
/// How long other requests keep using an expired cache entry while one re-checks it.
constexpr auto kRefreshGrace = std::chrono::seconds(2);

/// Cache policy shared by tokens and job states: true when `e` may be used now;
/// otherwise, with `claim`, marks this caller as the one re-checking it.
template <class Entry>
bool usable(Entry& e, std::chrono::steady_clock::time_point now, bool claim) {
  if (e.expires > now) return true;
  const bool refreshing = e.refreshing_since != std::chrono::steady_clock::time_point{} &&
                          now - e.refreshing_since < kRefreshGrace;
  if (refreshing) return true;
  if (claim) e.refreshing_since = now;
  return false;
}
}  // namespace

std::optional<Principal> Service::cached_principal(const std::string& token_hash, bool claim) const {
  std::lock_guard lk(cache_m_);
  auto it = token_cache_.find(token_hash);
  if (it == token_cache_.end() || !usable(it->second, std::chrono::steady_clock::now(), claim)) return std::nullopt;
  return it->second.principal;
}

std::optional<Response> Service::answer_from_memory(Request& r) const noexcept {
  try {
    if (opt_.job_status_cache_s <= 0 || r.method != "GET" || r.target.rfind("/v1/jobs/", 0) != 0)
      return std::nullopt;
    parse_target(r.target, r.path, r.query);
    const Route& route = router_.match(r);
    if (route.pattern != "/v1/jobs/{jid}" || route.access != Access::Read) return std::nullopt;
    std::string token;
    if (!bearer_token(r, token)) return std::nullopt;
    const auto principal = cached_principal(sha256_hex(token), false);
    if (!principal) return std::nullopt;
    r.principal = *principal;
    const std::int64_t id = id_param(r, "jid", "job");
    std::lock_guard lk(jobs_m_);
    auto it = job_cache_.find(id);
    if (it == job_cache_.end() || !usable(it->second, std::chrono::steady_clock::now(), false) ||
        !visible(r.principal, it->second.org))
      return std::nullopt;
    return json_response(200, it->second.body);
  } catch (...) {
    return std::nullopt;  // the ordinary path answers (and explains any error)
  }
}

std::string Service::job_status_body(const Request& r) const {
  const std::int64_t id = id_param(r, "jid", "job");
  const auto now = std::chrono::steady_clock::now();
  if (opt_.job_status_cache_s > 0) {
    std::lock_guard lk(jobs_m_);
    if (auto it = job_cache_.find(id); it != job_cache_.end() && usable(it->second, now, true)) {
      if (!visible(r.principal, it->second.org)) throw ApiError(404, "not_found", "no job " + std::to_string(id));
      return it->second.body;
    }
  }
  db::JobQueue q(pool_);
  const db::JobStatus s = job_for(q, r);
  std::string body = job_json(s).dump();
  if (opt_.job_status_cache_s > 0) {
    std::lock_guard lk(jobs_m_);
    if (job_cache_.size() > 10000) job_cache_.clear();
    job_cache_[id] = {s.org, body, now + std::chrono::microseconds(static_cast<long>(opt_.job_status_cache_s * 1e6))};
  }
  return body;
}

void Service::forget_job(std::int64_t id) const {
  std::lock_guard lk(jobs_m_);
  job_cache_.erase(id);
}

Response Service::error_from_current_exception() noexcept {
  try {
    try {
      throw;
    } catch (const ApiError& e) {
      return error_response(e);
    } catch (const InputError& e) {
      return error_response(ApiError(400, "bad_request", e.what(), field_of(e.what())));
    } catch (const db::DbError& e) {
      const std::string& s = e.sqlstate();
      if (s.rfind("08", 0) == 0 || s == "53300" || s == "57P01" || s == "57P03")
        return error_response(ApiError(503, "unavailable", e.what()));
      if (s == "23505" || s == "40001") return error_response(ApiError(409, "conflict", e.what()));
      if (s.rfind("22", 0) == 0) return error_response(ApiError(400, "bad_request", e.what()));
      return error_response(ApiError(500, "internal", e.what()));
    } catch (const std::exception& e) {
      return error_response(ApiError(500, "internal", e.what()));
    }
  } catch (...) {
    Response r;
    r.status = 500;
    r.body = R"({"error":{"code":"internal","message":"unknown error"}})";
    return r;
  }
}

Response Service::handle(const Route& route, Request& request) const noexcept {
  try {
    if (!route.handle) throw ApiError(500, "internal", "route has no handler");
    return route.handle(request);
  } catch (...) {
    return error_from_current_exception();
  }
}

std::unique_ptr<UploadSink> Service::open_upload(const Route& route, Request& request) const {
  if (!route.open_upload) throw ApiError(500, "internal", "route takes no upload");
  return route.open_upload(request);
}

void Service::build_routes() {
  db::Pool& pool = pool_;
  const ServiceOptions opt = opt_;
  const Validators validators = validators_;

  router_.add({"GET", "/healthz", Access::Public, BodyKind::None, "liveness and database check",
               [&pool](Request&) {
                 try {
                   auto c = pool.acquire();
                   c->exec("SELECT 1");
                   return ok({{"status", "ok"}, {"db", "ok"}});
                 } catch (const std::exception&) {
                   return json_response(503, json{{"status", "degraded"}, {"db", "unavailable"}}.dump());
                 }
               },
               {}});

  // ---------------------------------------------------------- tokens
  router_.add({"POST", "/v1/tokens", Access::Admin, BodyKind::Json, "create a token (admin)",
               [&pool](Request& r) {
                 json j = parse_body(r);
                 JsonObject o(j, "");
                 std::string role_name = o.string_or("role", "", {"viewer", "crew", "admin"});
                 if (role_name.empty()) o.fail("role", "missing required field");
                 std::string org = o.string_or("org", "default");
                 std::string label = o.string_or("label", "");
                 o.finish();
                 auto c = pool.acquire();
                 std::string secret = create_token(*c, *parse_role(role_name), org, label);
                 return created({{"token", secret}, {"role", role_name}, {"org", org}});
               },
               {}});

  // ---------------------------------------------------------- campaigns
  router_.add({"POST", "/v1/campaigns", Access::Write, BodyKind::Json, "create a campaign",
               [&pool](Request& r) {
                 json j = parse_body(r);
                 JsonObject o(j, "");
                 db::Campaign k;
                 k.org = r.principal.org;
                 k.name = o.string("name");
                 if (k.name.empty()) o.fail("name", "must not be empty");
                 JsonObject imu = o.object("imu");
                 k.imu_model = imu.string("model");
                 k.imu_serial = imu.string("serial");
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

  // ---------------------------------------------------------- flights
  router_.add({"POST", "/v1/campaigns/{cid}/flights", Access::Write, BodyKind::Json,
               "create a flight",
               [&pool](Request& r) {
                 auto c = pool.acquire();
                 db::Campaign k = campaign_for(*c, r, "cid");
                 json j = parse_body(r);
                 JsonObject o(j, "");
                 db::Flight f;
                 f.campaign_id = k.id;
                 f.name = o.string("name");
                 if (f.name.empty()) o.fail("name", "must not be empty");
                 f.date = o.string("date");
                 check_date(f.date);
                 json refs = json::array();
                 for (JsonObject& ref : o.objects("reference")) {
                   json x = {{"lat_deg", ref.number("lat_deg", -90.0, 90.0)},
                             {"lon_deg", ref.number("lon_deg", -180.0, 360.0)},
                             {"h_m", ref.number("h_m", -1000.0, 20000.0)}};
                   bool g = ref.has("g_mgal"), dg = ref.has("dg_mgal");
                   if (g == dg) ref.fail("g_mgal", "give exactly one of g_mgal and dg_mgal");
                   if (g) x["g_mgal"] = ref.number("g_mgal", 9.7e5, 9.9e5);
                   if (dg) x["dg_mgal"] = ref.number("dg_mgal", -1000.0, 1000.0);
                   ref.finish();
                   refs.push_back(x);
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

  // ---------------------------------------------------------- uploads
  for (const std::string kind : {"imu", "gnss"}) {
    router_.add({"PUT", "/v1/flights/{fid}/" + kind, Access::Write, BodyKind::Stream,
                 "upload (or resume uploading) the raw " + kind + " file",
                 {},
                 [&pool, opt, validators, kind](Request& r) -> std::unique_ptr<UploadSink> {
                   std::int64_t flight = 0;
                   {
                     auto c = pool.acquire();
                     flight = flight_for(*c, r).id;
                   }
                   return open_upload_sink(pool, flight, kind, r, opt.max_upload_bytes,
                                           validators.file);
                 }});
    router_.add({"GET", "/v1/flights/{fid}/" + kind, Access::Read, BodyKind::None,
                 "state of the " + kind + " upload (size, SHA-256, resume offset)",
                 [&pool, kind](Request& r) {
                   auto c = pool.acquire();
                   db::Flight f = flight_for(*c, r);
                   return ok(upload_status(*c, f.id, kind));
                 },
                 {}});
  }

  // ---------------------------------------------------------- calibrations
  router_.add({"POST", "/v1/calibrations", Access::Write, BodyKind::Json,
               "store a calibration document",
               [&pool, validators](Request& r) {
                 json j = parse_body(r);
                 JsonObject o(j, "");
                 db::Calibration k;
                 k.org = r.principal.org;
                 k.method = o.string_or("method", "", {"bsc", "bssc", "thermal", "lut"});
                 if (k.method.empty()) o.fail("method", "missing required field");
                 k.imu_serial = o.string("imu_serial");
                 const json* doc = o.raw("document");
                 if (!doc) o.fail("document", "missing required field");
                 if (!doc->is_object()) o.fail("document", "expected an object");
                 o.finish();
                 if (validators.calibration) {
                   try {
                     validators.calibration(*doc);
                   } catch (const InputError& e) {
                     throw InputError(std::string("document.") + e.what());
                   }
                 }
                 k.document_json = doc->dump();
                 auto c = pool.acquire();
                 return created({{"id", db::create_calibration(*c, k)}});
               },
               {}});
  router_.add({"GET", "/v1/calibrations/{kid}", Access::Read, BodyKind::None,
               "a calibration document",
               [&pool](Request& r) {
                 auto c = pool.acquire();
                 std::int64_t id = id_param(r, "kid", "calibration");
                 auto k = db::get_calibration(*c, id);
                 if (!k || !visible(r.principal, k->org))
                   throw ApiError(404, "not_found", "no calibration " + std::to_string(id));
                 return ok({{"id", k->id},
                            {"method", k->method},
                            {"imu_serial", k->imu_serial},
                            {"document", json::parse(k->document_json)},
                            {"created_at", k->created_at}});
               },
               {}});

  // ---------------------------------------------------------- jobs
  router_.add({"POST", "/v1/flights/{fid}/jobs", Access::Write, BodyKind::Json,
               "queue a processing job",
               [&pool, opt, validators](Request& r) {
                 auto c = pool.acquire();
                 db::Flight f = flight_for(*c, r);
                 json j = parse_body(r);
                 JsonObject o(j, "");
                 const json* config = o.raw("config");
                 json cfg = config ? *config : json::object();
                 if (!cfg.is_object()) o.fail("config", "expected an object");
                 std::optional<std::int64_t> cal;
                 if (const json* k = o.raw("calibration_id"); k && !k->is_null()) {
                   if (!k->is_number_integer()) o.fail("calibration_id", "expected an integer or null");
                   cal = k->get<std::int64_t>();
                 }
                 o.finish();
                 if (validators.config) {
                   try {
                     validators.config(cfg);
                   } catch (const InputError& e) {
                     const std::string m = e.what();
                     throw InputError(m.rfind("config", 0) == 0 ? m : "config." + m);
                   }
                 }
                 if (cal) {
                   auto k = db::get_calibration(*c, *cal);
                   if (!k || k->org != f.org)
                     throw ApiError(400, "bad_request", "calibration_id: no calibration " +
                                        std::to_string(*cal), "calibration_id");
                 }
                 for (const char* kind : {"imu", "gnss"})
                   if (!db::find_upload(*c, f.id, kind, "complete"))
                     throw ApiError(409, "missing_input",
                                    std::string("flight ") + std::to_string(f.id) + " has no complete " +
                                        kind + " upload");
                 db::JobSpec spec;
                 spec.flight_id = f.id;
                 spec.org = f.org;
                 spec.config_json = cfg.dump();
                 spec.calibration_id = cal;
                 spec.max_attempts = opt.job_max_attempts;
                 db::Transaction tx(*c);
                 std::int64_t id = db::JobQueue::enqueue(*c, spec);
                 tx.commit();
                 return json_response(202, json{{"job_id", id}, {"state", to_string(db::JobState::Queued)}}.dump());
               },
               {}});
  router_.add({"GET", "/v1/flights/{fid}/jobs", Access::Read, BodyKind::None,
               "the jobs of a flight, newest first",
               [&pool](Request& r) {
                 auto c = pool.acquire();
                 db::Flight f = flight_for(*c, r);
                 db::Result ids = c->exec("SELECT id FROM jobs WHERE flight_id = $1 ORDER BY id DESC LIMIT 100",
                                          db::Params().int64(f.id));
                 db::JobQueue q(pool);
                 json arr = json::array();
                 for (int i = 0; i < ids.rows(); ++i)
                   if (auto s = q.status(ids.int64(i, 0))) arr.push_back(job_json(*s));
                 return ok({{"jobs", arr}});
               },
               {}});
  router_.add({"GET", "/v1/jobs/{jid}", Access::Read, BodyKind::None,
               "state and progress of a job",
               [this](Request& r) { return json_response(200, job_status_body(r)); },
               {}});
  router_.add({"GET", "/v1/jobs/{jid}/events", Access::Read, BodyKind::None, "the log of a job",
               [&pool](Request& r) {
                 db::JobQueue q(pool);
                 db::JobStatus s = job_for(q, r);
                 json arr = json::array();
                 for (const auto& e : q.events(s.id))
                   arr.push_back({{"at", e.at}, {"attempt", e.attempt}, {"kind", e.kind},
                                  {"message", e.message}});
                 return ok({{"job_id", s.id}, {"events", arr}});
               },
               {}});
  router_.add({"POST", "/v1/jobs/{jid}/cancel", Access::Write, BodyKind::None, "cancel a job",
               [&pool, this](Request& r) {
                 db::JobQueue q(pool);
                 db::JobStatus s = job_for(q, r);
                 auto state = q.cancel(s.id);
                 forget_job(s.id);
                 return json_response(202, json{{"job_id", s.id}, {"state", to_string(state ? *state : s.state)},
                                                {"cancel_requested", true}}.dump());
               },
               {}});

  // ---------------------------------------------------------- results
  router_.add({"GET", "/v1/flights/{fid}/gravity", Access::Read, BodyKind::None,
               "the gravity product of the latest successful job (JSON or ?format=csv)",
               [&pool](Request& r) {
                 auto c = pool.acquire();
                 db::Flight f = flight_for(*c, r);
                 std::optional<std::int64_t> job;
                 if (auto it = r.query.find("job"); it != r.query.end()) {
                   // A given job's product (e.g. with and without calibration side by side).
                   Request jr;
                   jr.params["jid"] = it->second;
                   const std::int64_t id = id_param(jr, "jid", "job");
                   db::Result ok_job = c->exec(
                       "SELECT 1 FROM result_sets r JOIN jobs j ON j.id = r.job_id"
                       " WHERE r.job_id = $1 AND r.flight_id = $2 AND j.state = 'succeeded'",
                       db::Params().int64(id).int64(f.id));
                   if (ok_job.rows() == 0)
                     throw ApiError(404, "not_found", "job " + std::to_string(id) + " has no results for flight " +
                                                          std::to_string(f.id), "job");
                   job = id;
                 } else {
                   job = db::latest_result_job(*c, f.id);
                 }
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
               },
               {}});
  router_.add({"GET", "/v1/flights/{fid}/closure", Access::Read, BodyKind::None,
               "closure.json of the latest successful job",
               [&pool](Request& r) {
                 auto c = pool.acquire();
                 db::Flight f = flight_for(*c, r);
                 auto job = db::latest_result_job(*c, f.id);
                 auto doc = job ? db::closure_document(*c, *job) : std::nullopt;
                 if (!doc) throw ApiError(404, "not_found", "flight " + std::to_string(f.id) + " has no closure yet");
                 return json_response(200, *doc);
               },
               {}});
  router_.add({"GET", "/v1/flights/{fid}/lines", Access::Read, BodyKind::None,
               "lines.json of the latest successful job",
               [&pool](Request& r) {
                 auto c = pool.acquire();
                 db::Flight f = flight_for(*c, r);
                 auto job = db::latest_result_job(*c, f.id);
                 auto doc = job ? db::lines_document(*c, *job) : std::nullopt;
                 if (!doc) throw ApiError(404, "not_found", "flight " + std::to_string(f.id) + " has no lines yet");
                 return json_response(200, *doc);
               },
               {}});
  router_.add({"GET", "/v1/campaigns/{cid}/closures", Access::Read, BodyKind::None,
               "closure table of a campaign: one row per flight",
               [&pool](Request& r) {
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
               },
               {}});
}

}  // namespace strapgrav::api
