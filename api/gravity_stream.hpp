/**
 * @file gravity_stream.hpp
 * @brief The body of `GET /v1/flights/{fid}/gravity`, streamed page by page
 *        from the database as CSV (gravity.csv: header, DESIGN.md columns) or
 *        JSON (`{"job_id":..,"columns":[..],"rows":[[..],..]}`), with one
 *        page of rows in memory.
 */
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "api/types.hpp"
#include "db/pool.hpp"

namespace strapgrav::api {

/// Output format of the gravity product.
enum class GravityFormat { Csv, Json };

/**
 * @brief Makes the streamed body of a job's gravity rows.
 * @param pool database (a connection is borrowed for each page only)
 * @param job_id the job whose result set is served
 * @param format CSV or JSON
 * @param page_rows rows fetched per page (one page in memory)
 */
std::shared_ptr<BodySource> gravity_body(db::Pool& pool, std::int64_t job_id, GravityFormat format,
                                         int page_rows = 4000);

}  // namespace strapgrav::api
