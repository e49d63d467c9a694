/**
 * @file types.hpp
 * @brief Transport-neutral request/response types of the HTTP API, the error
 *        type that maps to `{"error":{"code":..,"message":..}}`, roles, and
 *        the upload sink that the HTTP layer streams request bodies into.
 *
 * Nothing here depends on Boost.Beast: server/service/http_* translates.
 */
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace strapgrav::api {

/// Token roles (DESIGN.md): crew uploads and processes, viewer reads, admin does everything.
enum class Role { Viewer, Crew, Admin };

/// "viewer" | "crew" | "admin".
std::string to_string(Role r);
/// Parses a role name; std::nullopt when unknown.
std::optional<Role> parse_role(const std::string& s);

/// The authenticated caller.
struct Principal {
  std::int64_t token_id = 0;  ///< token id (0: unauthenticated)
  Role role = Role::Viewer;   ///< role
  std::string org;            ///< organization
  /// True for admins, who see every organization.
  [[nodiscard]] bool admin() const noexcept { return role == Role::Admin; }
};

/// An API error: HTTP status, machine-readable code, human message, optional field.
class ApiError : public std::runtime_error {
 public:
  /// @param status HTTP status; @param code e.g. "not_found"; @param message for humans
  ApiError(int status, std::string code, const std::string& message, std::string field = {});
  /// HTTP status.
  [[nodiscard]] int status() const noexcept { return status_; }
  /// Machine-readable code.
  [[nodiscard]] const std::string& code() const noexcept { return code_; }
  /// The offending request field (JSON path), if any.
  [[nodiscard]] const std::string& field() const noexcept { return field_; }
  /// What the log line of the answer adds (Response::log_note), e.g. the database error behind it.
  [[nodiscard]] const std::string& log_note() const noexcept { return log_note_; }
  /// Sets log_note(); returns *this.
  ApiError& with_log_note(std::string note) {
    log_note_ = std::move(note);
    return *this;
  }

 private:
  int status_;
  std::string code_;
  std::string field_;
  std::string log_note_;
};

/// A request as the API sees it (header fields lower-case).
struct Request {
  std::string method;                          ///< GET, PUT, …
  std::string target;                          ///< raw target (path?query)
  std::string path;                            ///< decoded path
  std::map<std::string, std::string> query;    ///< decoded query parameters
  std::map<std::string, std::string> headers;  ///< lower-case name -> value
  std::optional<std::uint64_t> content_length; ///< Content-Length, if sent
  std::string body;                            ///< body (JSON routes only)
  std::map<std::string, std::string> params;   ///< path parameters ({cid} -> "7")
  Principal principal;                         ///< set by authorization
  /// A header value or "" when absent.
  [[nodiscard]] std::string header(const std::string& lower_name) const;
};

/**
 * @brief A response body produced piece by piece, so that a large result is
 *        never held whole (sent with chunked transfer encoding). The HTTP
 *        layer calls next() on a handler thread (it may use the database)
 *        until it returns false; the source is destroyed when the response
 *        is done or the connection broke.
 */
class BodySource {
 public:
  virtual ~BodySource() = default;
  /**
   * @brief Appends the next piece of the body to `out` (empty on entry).
   * @return false once the body is complete (`out` may hold a last piece)
   * @throws anything on failure: the connection is then closed without the
   *         final chunk, so the client sees a truncated body, never a short one
   */
  virtual bool next(std::string& out) = 0;
};

/// A response.
struct Response {
  int status = 200;                                         ///< HTTP status
  std::string content_type = "application/json";            ///< Content-Type
  std::string body;                                         ///< body
  std::vector<std::pair<std::string, std::string>> headers; ///< extra headers
  bool close = false;                                       ///< close the connection after sending
  std::shared_ptr<BodySource> stream;                       ///< when set: the body, streamed (`body` unused)
  /// For the service log only, never sent: what failed behind an error
  /// answered in our own words (the statement name and SQLSTATE of a
  /// database error, never its text or values). Logged when not empty.
  std::string log_note;
};

/// A JSON response from serialized text.
Response json_response(int status, std::string body);
/// Compact JSON text of `j`; bytes that are not UTF-8 become U+FFFD (never throws type_error 316).
std::string json_text(const nlohmann::json& j);
/// The error body for an ApiError (the message's invalid UTF-8 replaced, see json_text).
Response error_response(const ApiError& e);

/**
 * @brief Receives an upload body in pieces. The HTTP layer calls write() for
 *        each piece (at most a chunk), then finish() once the declared body
 *        is in, or abort() when the connection broke or timed out.
 *        write()/finish() may throw ApiError (e.g. 422 validation failure).
 */
class UploadSink {
 public:
  virtual ~UploadSink() = default;
  /// Stores the next piece of the body.
  virtual void write(const char* data, std::size_t size) = 0;
  /// Completes the request (stores, validates) and gives the response.
  virtual Response finish() = 0;
  /// The body ended early: keep what is stored so that the client can resume.
  virtual void abort() noexcept = 0;
  /// Called once after finish(), when the response is on its way: slow
  /// housekeeping the client need not wait for (deleting a replaced file).
  virtual void after_response() noexcept {}
};

}  // namespace strapgrav::api
