/**
 * @file upload_sink.hpp
 * @brief Streams an upload body into PostgreSQL chunks with SHA-256, resumable
 *        by offset (see api/service.hpp for the protocol).
 */
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "api/service.hpp"
#include "api/types.hpp"
#include "db/pool.hpp"

namespace strapgrav::api {

/**
 * @brief Checks the declared length and range of an upload request against
 *        the stored state and opens its sink (ApiError 400/409/411/413 on
 *        refusal). The request body has not been read yet.
 * @param flight flight id (access already checked); @param kind imu | gnss
 * @param gnss_format the flight's GNSS CSV layout, handed to the validator
 */
std::unique_ptr<UploadSink> open_upload_sink(db::Pool& pool, std::int64_t flight,
                                             const std::string& kind, const Request& request,
                                             std::uint64_t max_upload_bytes,
                                             const FileValidator& validator,
                                             const nlohmann::json& gnss_format = nlohmann::json::object());

}  // namespace strapgrav::api
