/**
 * @file file_validator.hpp
 * @brief The upload validator of the service: a stored IMU or GNSS file is
 *        read whole, record by record, by the engine's readers
 *        (engine/formats/series_check.hpp), so that a file the processing
 *        could not read is refused at upload time with the reader's message
 *        (source, line or record, column) instead of failing a job later.
 */
#pragma once

#include "api/service.hpp"

namespace strapgrav::api {

/**
 * @brief The validator plugged into api::Validators::file by `serve`.
 *
 * `imu`: imu.csv, Waypoint IMR or SGB; `gnss`: gnss.csv or RTKLIB .pos,
 * each found by its content as `process` finds it. Every record is decoded
 * and checked (finite numbers, strictly increasing time, latitude range,
 * positive sigmas) in one pass with one block in memory; a file that matches
 * no format (with what it holds), or without a single record, is refused.
 * Throws strapgrav::InputError "NAME:LINE: message".
 */
FileValidator engine_file_validator();

}  // namespace strapgrav::api
