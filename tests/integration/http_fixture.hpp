/**
 * @file http_fixture.hpp
 * @brief The HTTP API in-process on loopback for the integration tests
 *        (test_http, test_http_uploads): the Beast server, a test file
 *        validator and the worker pool with the test runner
 *        (service_suite.hpp), on the test executable's PostgreSQL; tokens
 *        of two organizations and an admin.
 */
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <random>
#include <thread>

#include "api/crypto.hpp"
#include "db/connection.hpp"
#include "engine/formats/json_reader.hpp"
#include "server/service/service_database.hpp"
#include "tests/integration/pg_fixture.hpp"
#include "tests/integration/service_suite.hpp"

namespace strapgrav::testing {

using namespace std::chrono_literals;
using nlohmann::json;


inline constexpr std::uint64_t kUploadLimit = 16u << 20;

inline std::string pseudo_random(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::string s(n, '\0');
  for (auto& ch : s) ch = static_cast<char>(rng() & 0xff);
  s[0] = 't';  // not "BAD": passes the test validator
  return s;
}

/// The fixture: one service for the whole suite (SetUpTestSuite).
class Http : public ::testing::Test, public ServiceSuite {
 protected:
  static inline std::string crew_a, viewer_a, crew_b, viewer_b, admin;
  static inline unsigned short port = 0;

  static void SetUpTestSuite() {
    server::set_log_quiet(true);
    pool = new db::Pool(PgEnvironment::conninfo(), 32);
    {
      auto c = pool->acquire();
      strapgrav::testing::truncate_all(*c);
      crew_a = api::create_token(*c, api::Role::Crew, "org-a", "crew a");
      viewer_a = api::create_token(*c, api::Role::Viewer, "org-a", "viewer a");
      crew_b = api::create_token(*c, api::Role::Crew, "org-b", "crew b");
      viewer_b = api::create_token(*c, api::Role::Viewer, "org-b", "viewer b");
      admin = api::create_token(*c, api::Role::Admin, "ops", "admin");
    }
    api::ServiceOptions so;
    so.max_upload_bytes = kUploadLimit;
    api::Validators v;
    v.file = [](std::istream& in, const api::UploadedFile& file) {
      std::string line;
      std::getline(in, line);
      if (line.rfind("BAD", 0) == 0) throw InputError(file.kind + " line 1: expected the header 'time_s,...'");
      if (line.rfind("DBDOWN", 0) == 0) throw db::DbError("server closed the connection unexpectedly", "08006");
    };
    service = new api::Service(*pool, so, v);
    server::HttpOptions h;
    h.port = 0;
    h.header_timeout = 3s;
    h.body_timeout = 2s;
    http = new server::HttpServer(*service, h);
    http->start();
    port = http->port();
    // The heartbeat: cancel must not wait for it (NOTIFY pokes the heartbeat).
    start_workers(/*lease_s=*/20, /*heartbeat_s=*/5, /*rescue_s=*/0.5);
  }

  static void TearDownTestSuite() { stop_service(); }

  static Reply upload(Client& c, std::int64_t fid, const std::string& kind, const std::string& data,
                      const std::map<std::string, std::string>& headers = {}) {
    return c.send("PUT", "/v1/flights/" + std::to_string(fid) + "/" + kind, data, headers);
  }
  static std::int64_t scalar(const std::string& sql) {
    auto c = pool->acquire();
    return c->exec(sql).int64(0, 0);
  }
  /// Polls `cond` until it holds or `limit` passed (generous: a loaded
  /// 2-core CI stretches every step); returns whether it held.
  static bool wait_until(const std::function<bool()>& cond, std::chrono::milliseconds limit = 60s) {
    const auto t0 = std::chrono::steady_clock::now();
    while (!cond()) {
      if (std::chrono::steady_clock::now() - t0 > limit) return false;
      std::this_thread::sleep_for(10ms);
    }
    return true;
  }
  /// Seconds between two instants the database recorded (`later_sql` − `earlier_sql`, each a timestamptz query).
  static double db_seconds(const std::string& later_sql, const std::string& earlier_sql) {
    auto c = pool->acquire();
    return c->exec("SELECT extract(epoch FROM (" + later_sql + ") - (" + earlier_sql + "))::float8").real(0, 0);
  }
  static json wait_job(Client& c, std::int64_t jid, const std::string& state, std::chrono::milliseconds limit = 60s) {
    auto t0 = std::chrono::steady_clock::now();
    json j;
    while (std::chrono::steady_clock::now() - t0 < limit) {
      j = c.get("/v1/jobs/" + std::to_string(jid)).json();
      if (j.value("state", "") == state) return j;
      std::this_thread::sleep_for(20ms);
    }
    return j;
  }
  /// Writes a raw request head (and optional body prefix) and returns the connection.
  static boost::beast::tcp_stream raw_request(const std::string& head, const std::string& body_prefix = {}) {
    auto s = Client::raw(port);
    boost::asio::write(s.socket(), boost::asio::buffer(head));
    if (!body_prefix.empty()) boost::asio::write(s.socket(), boost::asio::buffer(body_prefix));
    return s;
  }
};


}  // namespace strapgrav::testing
