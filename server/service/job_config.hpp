/**
 * @file job_config.hpp
 * @brief The processing config a job's child process runs with: the job's own
 *        config completed from its flight and campaign.
 */
#pragma once

#include <nlohmann/json.hpp>

#include "db/connection.hpp"
#include "db/job_queue.hpp"

namespace strapgrav::server {

/**
 * @brief The job's config completed with the campaign's lever arm and the
 *        flight's parking references, unless the job's config gives them.
 *
 * Each stored reference becomes an element of the processing config's
 * "reference" (engine/processing/processing_config.cpp): `dg_mgal` as stored
 * or from `g_mgal` − γ at the point, and `dgn_mgal`/`dge_mgal` when the flight
 * carries them. A flight without references gives an empty list (the
 * relative closure needs none). Throws PermanentJobError when the flight is gone.
 */
nlohmann::json effective_job_config(db::Connection& c, const db::ClaimedJob& job);

}  // namespace strapgrav::server
