/**
 * @file engine_validators.hpp
 * @brief The engine's checks plugged into the API by `serve` and `demo`:
 *        uploads read by the engine's readers (api/file_validator.hpp), job
 *        configs by the processing config's strict reader, calibration
 *        documents by the calibration reader.
 */
#pragma once

#include "api/service.hpp"

namespace strapgrav::api {

/**
 * @brief The validators of a service that runs the engine.
 *
 * A job's config may not name files on the server: `lines.plan` (a path the
 * command line reads beside its config) is refused with 400, since a path in
 * a request would let a client make the server open any file it can read.
 */
[[nodiscard]] Validators engine_validators();

}  // namespace strapgrav::api
