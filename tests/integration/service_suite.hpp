/**
 * @file service_suite.hpp
 * @brief The in-process service one test suite shares (the HTTP fixture of
 *        http_fixture.hpp, the service benchmarks of test_http_bench): the
 *        pool, the API, the Beast listener and the worker pool with the
 *        test runner; their teardown; and the requests that make a campaign
 *        and a flight through the API.
 *
 * The fixture's SetUpTestSuite makes the pool, the service and the listener
 * with its own options (database, limits, timeouts), then start_workers();
 * its TearDownTestSuite calls stop_service(). The parts are static: one
 * service per test executable, for every fixture deriving from this.
 */
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "api/service.hpp"
#include "db/pool.hpp"
#include "server/service/http_server.hpp"
#include "server/service/service_log.hpp"
#include "server/service/worker_pool.hpp"
#include "tests/integration/http_client.hpp"
#include "tests/integration/test_runner.hpp"

namespace strapgrav::testing {

/// The service of a test suite and the requests its tests share.
struct ServiceSuite {
  static inline db::Pool* pool = nullptr;               ///< the service's connections
  static inline api::Service* service = nullptr;        ///< the API
  static inline server::HttpServer* http = nullptr;     ///< its listener on loopback
  static inline server::WorkerPool* workers = nullptr;  ///< the jobs' workers (the test runner)

  /// Starts two workers on `pool` with the test runner, polling every 0.2 s
  /// (a test waits for jobs, not for the poll), with the given lease,
  /// heartbeat and rescuer periods.
  static void start_workers(double lease_s, double heartbeat_s, double rescue_s = server::WorkerOptions{}.rescue_s) {
    server::WorkerOptions w;
    w.workers = 2;
    w.lease_s = lease_s;
    w.heartbeat_s = heartbeat_s;
    w.poll_s = 0.2;
    w.rescue_s = rescue_s;
    workers = new server::WorkerPool(*pool, w, make_test_runner());
    workers->start();
  }

  /// Stops the workers and the listener, then frees the four parts (for TearDownTestSuite).
  static void stop_service() {
    workers->stop();
    http->stop();
    delete workers;
    delete http;
    delete service;
    delete pool;
  }

  /// POST /v1/campaigns: a campaign "survey" of an iNAV-FMS; its id (a test failure unless 201).
  static std::int64_t make_campaign(Client& c) {
    Reply r = c.post("/v1/campaigns", {{"name", "survey"}, {"imu", {{"model", "iNAV-FMS"}, {"serial", "S1"}}},
                                       {"lever_arm_m", {0.1, 0.0, -1.2}}});
    EXPECT_EQ(r.status, 201) << r.body;
    return r.json().value("id", std::int64_t{0});
  }
  /// POST /v1/campaigns/{cid}/flights: a flight "F1" on `date` with one
  /// reference station; its id (a test failure unless 201).
  static std::int64_t make_flight(Client& c, std::int64_t cid, const std::string& date = "2024-06-01") {
    Reply r = c.post("/v1/campaigns/" + std::to_string(cid) + "/flights",
                     {{"name", "F1"}, {"date", date},
                      {"reference", {{{"lat_deg", 50.1}, {"lon_deg", 8.6}, {"h_m", 110.0}, {"g_mgal", 981000.0}}}}});
    EXPECT_EQ(r.status, 201) << r.body;
    return r.json().value("id", std::int64_t{0});
  }
};

}  // namespace strapgrav::testing
