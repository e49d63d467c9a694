/**
 * @file file_validator.hpp
 * @brief The upload validator of the service: a stored IMU or GNSS file is
 *        read whole, record by record, by the engine's readers
 *        (engine/series_io.hpp), so that a file the processing could not
 *        read is refused at upload time with the reader's message (source,
 *        line, column) instead of failing a job later.
 */
#pragma once

#include "api/service.hpp"

namespace strapgrav::api {

/**
 * @brief The validator plugged into api::Validators::file by `serve`.
 *
 * `imu`: imu.csv (time_s,dvx_mps,…,dthz_rad[,temp_c]); `gnss`: gnss.csv.
 * Every record is parsed and checked (finite numbers, strictly increasing
 * time, latitude range, positive sigmas) in one pass with one record in
 * memory; a file without a single record is refused too. Binary and
 * Waypoint IMR bodies are refused while the engine has no reader for them.
 * Throws strapgrav::InputError "NAME:LINE: message".
 */
FileValidator engine_file_validator();

}  // namespace strapgrav::api
