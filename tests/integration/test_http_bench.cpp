// Service benchmarks (CTest label "long"): upload throughput on loopback into
// a durable embedded PostgreSQL (target ≥ 100 MB/s), and GET /v1/jobs/{id}
// latency with 100 concurrent pollers while two jobs run (target p99 < 20 ms).
// Prints "[ measure ]" lines; asserts only loose bounds (shared CI machines).
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <thread>

#include "api/crypto.hpp"
#include "api/service.hpp"
#include "db/embedded_postgres.hpp"
#include "db/migrations.hpp"
#include "db/pool.hpp"
#include "server/service/http_server.hpp"
#include "server/service/service_log.hpp"
#include "server/service/worker_pool.hpp"
#include "tests/integration/http_client.hpp"
#include "tests/integration/test_runner.hpp"

using namespace strapgrav;
using namespace std::chrono_literals;
using nlohmann::json;
using strapgrav::testing::Client;

namespace {

struct Bench : ::testing::Test {
  static inline std::filesystem::path dir;
  static inline db::EmbeddedPostgres* pg = nullptr;
  static inline db::Pool* pool = nullptr;
  static inline api::Service* service = nullptr;
  static inline server::HttpServer* http = nullptr;
  static inline server::WorkerPool* workers = nullptr;
  static inline std::string token;

  static void SetUpTestSuite() {
    server::set_log_quiet(true);
    char tmpl[] = "/tmp/sgbench-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    ::chmod(tmpl, 0755);
    dir = tmpl;
    db::EmbeddedOptions o;
    o.data_dir = dir;
    o.durable = true;  // fsync on, as in production
    pg = new db::EmbeddedPostgres(o);
    {
      db::Connection c(pg->conninfo());
      db::migrate(c);
    }
    pool = new db::Pool(pg->conninfo(), 40);
    {
      auto c = pool->acquire();
      token = api::create_token(*c, api::Role::Crew, "bench", "");
    }
    api::ServiceOptions so;
    so.max_upload_bytes = 2ull << 30;
    service = new api::Service(*pool, so);
    server::HttpOptions h;
    h.port = 0;
    h.max_connections = 512;
    http = new server::HttpServer(*service, h);
    http->start();
    server::WorkerOptions w;
    w.workers = 2;
    w.lease_s = 30;
    w.heartbeat_s = 1;
    w.poll_s = 0.2;
    workers = new server::WorkerPool(*pool, w, strapgrav::testing::make_test_runner());
    workers->start();
  }
  static void TearDownTestSuite() {
    workers->stop();
    http->stop();
    delete workers;
    delete http;
    delete service;
    delete pool;
    delete pg;
    std::filesystem::remove_all(dir);
  }
  static std::int64_t flight(Client& c) {
    auto k = c.post("/v1/campaigns", {{"name", "b"}, {"imu", {{"model", "m"}, {"serial", "s"}}}, {"lever_arm_m", {0, 0, 0}}});
    auto f = c.post("/v1/campaigns/" + std::to_string(k.json()["id"].get<std::int64_t>()) + "/flights",
                    {{"name", "f"}, {"date", "2024-01-01"}, {"reference", json::array()}});
    return f.json()["id"];
  }
};

std::string payload(std::size_t n) {
  std::string s(n, '\0');
  std::uint64_t x = 0x9E3779B97F4A7C15ull;
  for (std::size_t i = 0; i + 8 <= n; i += 8) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    std::memcpy(&s[i], &x, 8);
  }
  return s;
}

}  // namespace

TEST_F(Bench, UploadThroughputOnLoopback) {
  Client c(http->port(), token);
  const std::int64_t fid = flight(c);
  const std::size_t mib = std::getenv("STRAPGRAV_BENCH_MIB") ? std::strtoul(std::getenv("STRAPGRAV_BENCH_MIB"), nullptr, 10) : 256;
  const std::string data = payload(mib << 20);
  double best = 0;
  for (int run = 0; run < 2; ++run) {
    std::string body = data;
    body[0] = static_cast<char>('a' + run);  // a new file each run (not the idempotent no-op)
    auto t0 = std::chrono::steady_clock::now();
    auto r = c.send("PUT", "/v1/flights/" + std::to_string(fid) + "/imu", body);
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(r.status, 201) << r.body;
    EXPECT_EQ(r.json()["sha256"], api::sha256_hex(body));
    double mbs = static_cast<double>(body.size()) / 1e6 / s;
    best = std::max(best, mbs);
    std::cout << "[ measure ] upload " << mib << " MiB: " << s << " s = " << mbs
              << " MB/s (loopback, durable embedded PostgreSQL, SHA-256 of file and chunks)\n";
  }
  std::cout << "[ measure ] upload throughput best " << best << " MB/s (target >= 100)\n";
  EXPECT_GT(best, 5.0);  // loose: CI machines are shared; the figure is the report
}

TEST_F(Bench, JobPollLatencyWith100PollersWhileTwoJobsRun) {
  Client c(http->port(), token);
  const std::int64_t fid = flight(c);
  ASSERT_EQ(c.send("PUT", "/v1/flights/" + std::to_string(fid) + "/imu", "time_s\n").status, 201);
  ASSERT_EQ(c.send("PUT", "/v1/flights/" + std::to_string(fid) + "/gnss", "time_s\n").status, 201);
  std::vector<std::int64_t> jobs;
  for (int i = 0; i < 2; ++i)
    jobs.push_back(c.post("/v1/flights/" + std::to_string(fid) + "/jobs", {{"config", {{"test_duration_s", 30}}}})
                       .json()["job_id"]);
  for (auto j : jobs) {
    for (int i = 0; i < 250; ++i) {
      if (c.get("/v1/jobs/" + std::to_string(j)).json()["state"] == "running") break;
      std::this_thread::sleep_for(20ms);
    }
    ASSERT_EQ(c.get("/v1/jobs/" + std::to_string(j)).json()["state"], "running");
  }
  const int pollers = 100;
  const auto duration = 5s;
  std::vector<std::vector<double>> lat(pollers);
  std::atomic<int> errors{0};
  std::vector<std::thread> threads;
  const auto t_end = std::chrono::steady_clock::now() + duration;
  for (int p = 0; p < pollers; ++p)
    threads.emplace_back([&, p] {
      Client mine(http->port(), token);
      const std::string target = "/v1/jobs/" + std::to_string(jobs[static_cast<std::size_t>(p % 2)]);
      while (std::chrono::steady_clock::now() < t_end) {
        auto t0 = std::chrono::steady_clock::now();
        auto r = mine.get(target);
        lat[static_cast<std::size_t>(p)].push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        if (r.status != 200) ++errors;
        std::this_thread::sleep_for(50ms);  // a dashboard polls; 100 of them ≈ 2000 req/s at most
      }
    });
  for (auto& t : threads) t.join();
  std::vector<double> all;
  for (auto& v : lat) all.insert(all.end(), v.begin(), v.end());
  std::sort(all.begin(), all.end());
  auto pct = [&](double q) { return all[static_cast<std::size_t>(q * static_cast<double>(all.size() - 1))]; };
  std::cout << "[ measure ] GET /v1/jobs/{id}: " << all.size() << " requests by " << pollers
            << " pollers in 5 s while 2 jobs run: p50 " << pct(0.5) << " ms, p99 " << pct(0.99)
            << " ms, max " << all.back() << " ms (target p99 < 20 ms)\n";
  EXPECT_EQ(errors.load(), 0);
  EXPECT_GT(all.size(), 1000u);
  EXPECT_LT(pct(0.99), 1000.0);  // loose: CI machines are shared; the figure is the report
  for (auto j : jobs) c.send("POST", "/v1/jobs/" + std::to_string(j) + "/cancel");
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
