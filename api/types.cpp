#include "api/types.hpp"

#include <nlohmann/json.hpp>

namespace strapgrav::api {

std::string to_string(Role r) {
  switch (r) {
    case Role::Viewer: return "viewer";
    case Role::Crew: return "crew";
    case Role::Admin: return "admin";
  }
  return "viewer";
}

std::optional<Role> parse_role(const std::string& s) {
  if (s == "viewer") return Role::Viewer;
  if (s == "crew") return Role::Crew;
  if (s == "admin") return Role::Admin;
  return std::nullopt;
}

ApiError::ApiError(int status, std::string code, const std::string& message, std::string field)
    : std::runtime_error(message), status_(status), code_(std::move(code)), field_(std::move(field)) {}

std::string Request::header(const std::string& lower_name) const {
  auto it = headers.find(lower_name);
  return it == headers.end() ? std::string() : it->second;
}

Response json_response(int status, std::string body) {
  Response r;
  r.status = status;
  r.body = std::move(body);
  return r;
}

std::string json_text(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

Response error_response(const ApiError& e) {
  nlohmann::json err = {{"code", e.code()}, {"message", e.what()}};
  if (!e.field().empty()) err["field"] = e.field();
  // A message may quote request bytes that are not UTF-8 (a path "%ff", a CSV
  // cell): dump() would throw (type_error 316) and turn a 4xx into a 500, so
  // invalid bytes are written as U+FFFD instead.
  Response r = json_response(e.status(), json_text(nlohmann::json{{"error", err}}));
  if (e.status() == 401) r.headers.emplace_back("WWW-Authenticate", "Bearer realm=\"strapgrav\"");
  r.log_note = e.log_note();
  return r;
}

}  // namespace strapgrav::api
