/**
 * @file route_helpers.hpp
 * @brief What the route handlers share: path parameters resolved to the
 *        resources the caller may see (404 otherwise, so that another
 *        organization's ids are not revealed), the JSON body, and the
 *        ordinary responses.
 */
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "api/types.hpp"
#include "db/catalog.hpp"
#include "db/connection.hpp"
#include "db/job_queue.hpp"

namespace strapgrav::api::detail {

/// The positive integer path parameter `name`; ApiError 404 "no WHAT V" when it is not one.
std::int64_t id_param(const Request& r, const std::string& name, const std::string& what);
/// The request body as a JSON object, parsed strictly (parse_json_text: no
/// duplicate key, NUL or number out of range); ApiError 400 naming the
/// offending field, or "body" when the body as a whole is not a JSON object.
nlohmann::json parse_body(const Request& r);
/// The documented byte limit of names, models, serials, organizations and
/// labels (README "Limits"): they are shown in lists and logs, not documents.
constexpr std::size_t kMaxNameBytes = 200;
/// `value`, the string of field `field`; ApiError 400 naming the field when it
/// is longer than kMaxNameBytes.
std::string limited_name(const std::string& field, std::string value);
/// True when `p` may see a resource of organization `org` (its own, or any for admins).
bool visible(const Principal& p, const std::string& org);
/// The campaign of path parameter `param`, if visible (else ApiError 404).
db::Campaign campaign_for(db::Connection& c, const Request& r, const std::string& param);
/// The flight of path parameter {fid}, if visible (else ApiError 404).
db::Flight flight_for(db::Connection& c, const Request& r);
/// The job of path parameter {jid}, if visible (else ApiError 404).
db::JobStatus job_for(db::JobQueue& q, const Request& r);
/// 201 with the JSON document.
Response created(const nlohmann::json& j);
/// 200 with the JSON document.
Response ok(const nlohmann::json& j);

}  // namespace strapgrav::api::detail
