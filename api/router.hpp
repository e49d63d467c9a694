/**
 * @file router.hpp
 * @brief The route table: method + path pattern ("/v1/flights/{fid}/imu"),
 *        who may call it, what body it takes, and its handler.
 *
 * The table is the single source of truth for the HTTP layer (which checks
 * access and body before reading the body) and for api/openapi.yaml (a test
 * compares the two).
 */
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "api/types.hpp"

namespace strapgrav::api {

/// Who may call a route.
enum class Access {
  Public,  ///< no token needed
  Read,    ///< viewer, crew, admin
  Write,   ///< crew, admin
  Admin,   ///< admin only
};

/// What body a route takes.
enum class BodyKind {
  None,    ///< no body (any sent body is read and ignored, within the JSON limit)
  Json,    ///< a JSON document, read whole (bounded by the JSON body limit)
  Stream,  ///< a raw file, streamed into an UploadSink (bounded by the upload limit)
};

/// One route.
struct Route {
  std::string method;    ///< HTTP method
  std::string pattern;   ///< path with {name} segments
  Access access;         ///< who may call it
  BodyKind body;         ///< body kind
  std::string summary;   ///< one line for humans (and the OpenAPI check)
  std::function<Response(Request&)> handle;                       ///< None/Json routes
  std::function<std::unique_ptr<UploadSink>(Request&)> open_upload;  ///< Stream routes
};

/// The route table with matching.
class Router {
 public:
  /// Adds a route (patterns must be unique per method).
  void add(Route r);
  /**
   * @brief Finds the route for a request and fills request.params.
   * Throws ApiError 404 when no pattern matches the path, 405 when the path
   * matches but not the method.
   */
  const Route& match(Request& request) const;
  /// Every route, in insertion order.
  [[nodiscard]] const std::vector<Route>& routes() const noexcept { return routes_; }

 private:
  std::vector<Route> routes_;
  static bool match_pattern(const std::string& pattern, const std::string& path,
                            std::map<std::string, std::string>& params);
};

/// Splits "path?query" into the decoded path and query map; throws ApiError 400 on bad escapes.
void parse_target(const std::string& target, std::string& path,
                  std::map<std::string, std::string>& query);

}  // namespace strapgrav::api
