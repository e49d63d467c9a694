// The Service: authorization and its token cache, the job-status cache, the
// mapping of exceptions to error responses, and the route table (the routes of
// each resource are in api/routes_*.cpp).
#include "api/service.hpp"

#include <algorithm>
#include <cctype>

#include "api/crypto.hpp"
#include "api/detail/resource_json.hpp"
#include "api/detail/route_helpers.hpp"
#include "db/job_queue.hpp"
#include "db/tokens.hpp"
#include "engine/core/error.hpp"

namespace strapgrav::api {

using nlohmann::json;
using namespace detail;

namespace {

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

}  // namespace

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
    std::uint64_t revocations = 0;
    {
      std::lock_guard lk(cache_m_);
      revocations = token_revocations_;
    }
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
    if (revocations != token_revocations_) {
      token_cache_.erase(hash);  // read before a revocation committed: ask again next time
    } else {
      if (token_cache_.size() > 10000) token_cache_.clear();
      token_cache_[hash] = {*known, now + std::chrono::milliseconds(static_cast<long>(opt_.token_cache_s * 1000))};
    }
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

void Service::forget_token(std::int64_t token_id) const {
  std::lock_guard lk(cache_m_);
  ++token_revocations_;
  std::erase_if(token_cache_, [&](const auto& e) { return e.second.principal.token_id == token_id; });
}

void Service::forget_job(std::int64_t id) const {
  std::lock_guard lk(jobs_m_);
  job_cache_.erase(id);
}

namespace {
/// Seconds a client should wait before repeating a request the database could not serve.
constexpr const char* kRetryAfterS = "1";
}  // namespace

Response database_error_response(const db::DbError& e) {
  // Our own words, chosen by the SQLSTATE class (db/db_error.hpp); the
  // statement name and SQLSTATE go to the log only (issue 13, defect 5).
  Response r;
  switch (e.failure()) {
    case db::DbFailure::Unavailable:
      r = error_response(ApiError(503, "unavailable",
                                  e.sqlstate() == "53300"
                                      ? "database busy (no free connection); try again shortly"
                                      : "database unavailable; try again shortly"));
      r.headers.emplace_back("Retry-After", kRetryAfterS);
      break;
    case db::DbFailure::Conflict:
      r = error_response(ApiError(409, "conflict", "the request conflicted with a concurrent change; try again"));
      break;
    case db::DbFailure::BadValue:
      r = error_response(ApiError(400, "bad_request", "a value was refused by the database"));
      break;
    case db::DbFailure::Internal:
      r = error_response(ApiError(500, "internal", "internal database error"));
      break;
  }
  r.log_note = e.what();
  return r;
}

Response Service::error_from_current_exception() noexcept {
  try {
    try {
      throw;
    } catch (const ApiError& e) {
      return error_response(e);
    } catch (const InputError& e) {
      return error_response(ApiError(400, "bad_request", e.what(), e.field()));
    } catch (const db::DbError& e) {
      return database_error_response(e);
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
  // The routes of each resource (api/routes_*.cpp), in the order of the route table.
  add_token_routes();
  add_campaign_routes();
  add_flight_routes();
  add_upload_routes();
  add_calibration_routes();
  add_job_routes();
  add_result_routes();
  add_campaign_product_routes();
  add_dashboard_routes();
}

}  // namespace strapgrav::api
