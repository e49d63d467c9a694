/**
 * @file resource_json.hpp
 * @brief The JSON documents of the API's resources (api/openapi.yaml):
 *        campaign, flight with its uploads and latest result, upload state,
 *        job status.
 */
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "db/catalog.hpp"
#include "db/connection.hpp"
#include "db/job_queue.hpp"

namespace strapgrav::api::detail {

/// A campaign.
nlohmann::json campaign_json(const db::Campaign& k);
/// The state of a flight's `kind` (imu | gnss) upload: the complete file and the partial one.
nlohmann::json upload_status(db::Connection& c, std::int64_t flight, const std::string& kind);
/// A flight with its uploads and the job of its latest result.
nlohmann::json flight_json(db::Connection& c, const db::Flight& f);
/// A job's status (GET /v1/jobs/{jid}).
nlohmann::json job_json(const db::JobStatus& s);

}  // namespace strapgrav::api::detail
