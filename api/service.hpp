/**
 * @file service.hpp
 * @brief The strapgrav HTTP API: the route table of DESIGN.md with its
 *        handlers, authorization (bearer tokens, roles, organizations),
 *        request validation and the streamed, resumable uploads.
 *
 * The HTTP layer (server/service/http_*) calls, for each request:
 * route() → authorize() → [body limits] → handle() or open_upload().
 * route() and authorize() run on the header alone, before any body is read.
 *
 * Uploads (`PUT /v1/flights/{fid}/imu|gnss`), see api/openapi.yaml:
 * - a whole file: `Content-Length` = file size, no range;
 * - a resumed or partial piece: `Content-Range: bytes START-END/TOTAL` or the
 *   query `?offset=START` (TOTAL is then the size declared when the upload
 *   began); START must equal the bytes already stored (`GET` the same path:
 *   `partial.received_bytes`), else 409 `offset_mismatch` whose message
 *   gives the offset; START 0 (`bytes 0-…`, `?offset=0`) while a partial
 *   upload with bytes stored exists is such a wrong start too (only a body
 *   without range or offset starts the file again);
 * - when the last byte is in, the file is checked by the file validator (the
 *   engine's readers); a refused file is deleted whole (422 with the
 *   reader's message); an identical re-upload (same SHA-256) is a no-op (200).
 */
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <unordered_map>
#include <istream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "api/router.hpp"
#include "api/types.hpp"
#include "db/pool.hpp"

namespace strapgrav::api {

/**
 * What a file validator is told of the upload it checks.
 */
struct UploadedFile {
  std::string kind;  ///< imu | gnss
  std::string name;  ///< how a message names the upload ("flight 7 imu upload")
  /// The flight's GNSS CSV layout, {"columns", "delimiter"} as the
  /// processing config's "gnss" has them; empty object: gnss.csv.
  nlohmann::json gnss_format = nlohmann::json::object();
};
/**
 * Checks a stored raw file read from `in`; throws strapgrav::InputError with
 * the reader's message to refuse it (422); any other exception is a failure
 * of the check, not of the file (a db::DbError of a lost connection: 503;
 * others: 500). See api/file_validator.hpp for the engine's.
 */
using FileValidator = std::function<void(std::istream& in, const UploadedFile& file)>;
/// Checks a processing configuration; throws strapgrav::InputError naming the field to refuse it.
using ConfigValidator = std::function<void(const nlohmann::json& config)>;
/// Checks a calibration document; throws strapgrav::InputError naming the field to refuse it.
using CalibrationValidator = std::function<void(const nlohmann::json& document)>;

/// Limits and defaults of the API.
struct ServiceOptions {
  std::uint64_t max_upload_bytes = 4ull << 30;  ///< largest raw file (413 above)
  std::size_t json_body_limit = 1 << 20;        ///< largest JSON body (413 above)
  int job_max_attempts = 3;                     ///< failed attempts before a job is failed
  double token_cache_s = 5;                     ///< known tokens are re-checked after this (revocation delay)
  /// `GET /v1/jobs/{jid}` answers from a copy of the job's row at most this
  /// old (0: always read the database). Progress changes only with the
  /// heartbeat, so a dashboard misses nothing; a cancel through this service
  /// drops the copy at once.
  double job_status_cache_s = 0.2;
};

/// Hooks by which the engine plugs its checks in (all optional).
struct Validators {
  FileValidator file;                ///< raw IMU/GNSS files
  ConfigValidator config;            ///< processing configs of jobs
  CalibrationValidator calibration;  ///< calibration documents
};

/// The API (thread-safe: handlers borrow pool connections).
class Service {
 public:
  /// @param pool database; @param options limits; @param validators engine hooks
  Service(db::Pool& pool, ServiceOptions options = {}, Validators validators = {});

  /// The route table.
  [[nodiscard]] const Router& router() const noexcept { return router_; }
  /// The limits in force.
  [[nodiscard]] const ServiceOptions& options() const noexcept { return opt_; }
  /// Finds the route (404/405 as ApiError) and fills request.params.
  const Route& route(Request& request) const;
  /// Checks the bearer token and role (401/403 as ApiError); sets request.principal.
  void authorize(const Route& route, Request& request) const;
  /// Runs a None/Json route; every failure becomes an error response (never throws).
  Response handle(const Route& route, Request& request) const noexcept;
  /**
   * @brief Opens the sink of a Stream route after checking the flight, the
   *        declared length and range, and the resume offset (ApiError on any
   *        refusal: 404, 409, 411, 413, 416). Runs before the body is read.
   */
  std::unique_ptr<UploadSink> open_upload(const Route& route, Request& request) const;
  /**
   * @brief Answers a request from memory alone, when it can: today
   *        `GET /v1/jobs/{jid}` with a cached token and a cached job status
   *        (see ServiceOptions::job_status_cache_s). Never touches the
   *        database and never throws, so the HTTP layer may call it on its
   *        I/O threads before handing the request to the handler pool;
   *        std::nullopt means "take the ordinary path" (which also gives
   *        every error).
   */
  std::optional<Response> answer_from_memory(Request& request) const noexcept;
  /// Maps the exception in flight (ApiError, InputError, DbError, …) to a response.
  static Response error_from_current_exception() noexcept;

 private:
  db::Pool& pool_;
  ServiceOptions opt_;
  Validators validators_;
  Router router_;
  // Cache entries past their time are re-checked by one request while the
  // others keep using them (no burst of identical queries when a popular
  // entry expires); refreshing_since is that request's start (epoch: none).
  struct CachedToken {
    Principal principal;
    std::chrono::steady_clock::time_point expires;
    std::chrono::steady_clock::time_point refreshing_since{};
  };
  mutable std::mutex cache_m_;
  mutable std::unordered_map<std::string, CachedToken> token_cache_;
  struct CachedJob {
    std::string org;   // for the visibility check
    std::string body;  // the response body
    std::chrono::steady_clock::time_point expires;
    std::chrono::steady_clock::time_point refreshing_since{};
  };
  mutable std::mutex jobs_m_;
  mutable std::unordered_map<std::int64_t, CachedJob> job_cache_;
  /**
   * The principal of a known token hash, if cached and fresh, or expired
   * while another request re-checks it. `claim`: when it is expired and
   * nobody re-checks it, this caller will (std::nullopt is returned).
   */
  std::optional<Principal> cached_principal(const std::string& token_hash, bool claim) const;
  /// The body of GET /v1/jobs/{jid} for `principal` (cached, see job_status_cache_s).
  std::string job_status_body(const Request& r) const;
  /// Drops the cached status of a job.
  void forget_job(std::int64_t id) const;
  /**
   * Drops every cached principal of token `token_id`, so that a token revoked
   * through this service is refused on its very next request; a lookup that
   * was in flight meanwhile does not cache its (older) answer.
   */
  void forget_token(std::int64_t token_id) const;
  /// Counts forget_token() calls (guarded by cache_m_); a lookup caches only if it did not change.
  mutable std::uint64_t token_revocations_ = 0;
  /// Fills the route table: /healthz, then the routes of each resource.
  void build_routes();
  // The routes of each resource, one file each (api/routes_*.cpp).
  void add_token_routes();        ///< POST/GET /v1/tokens, DELETE /v1/tokens/{tid}
  void add_campaign_routes();     ///< /v1/campaigns[/{cid}]
  void add_flight_routes();       ///< /v1/campaigns/{cid}/flights, /v1/flights/{fid}
  void add_upload_routes();       ///< /v1/flights/{fid}/imu|gnss
  void add_calibration_routes();  ///< /v1/calibrations[/{kid}]
  void add_job_routes();          ///< /v1/flights/{fid}/jobs, /v1/jobs/{jid}[/events|/cancel]
  void add_result_routes();       ///< gravity, closure, lines of a flight; closures of a campaign
  void add_campaign_product_routes();  ///< crossovers and products of a campaign
  void add_dashboard_routes();    ///< GET / and /static/{bundle}/{file} (web/, embedded)
};

/**
 * @brief The response to a database failure, in our own words chosen by its
 *        SQLSTATE class (503 unavailable with Retry-After, 409 conflict, 400,
 *        500); the statement name and SQLSTATE go into Response::log_note,
 *        the server's text nowhere.
 */
Response database_error_response(const db::DbError& e);

/// A token just made: its id (to revoke it by) and its secret (shown once, stored hashed).
struct IssuedToken {
  std::int64_t id = 0;  ///< tokens.id, for `DELETE /v1/tokens/{id}` and `strapgrav token revoke`
  std::string secret;   ///< the bearer token
};

/// Creates a token (org non-empty, org and label within the name limit; ApiError 400 otherwise).
IssuedToken issue_token(db::Connection& c, Role role, const std::string& org, const std::string& label);

/// Creates a token and returns its secret (stored hashed); see issue_token().
std::string create_token(db::Connection& c, Role role, const std::string& org,
                         const std::string& label);

}  // namespace strapgrav::api
