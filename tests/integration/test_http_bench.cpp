// Service benchmarks (CTest label "long"): validated upload throughput on
// loopback into a durable embedded PostgreSQL (target ≥ 100 MB/s: an IMU CSV
// parsed by the engine's reader while it is stored), and GET /v1/jobs/{id}
// latency with 100 concurrent pollers while two jobs run (target p99 < 20 ms).
// Prints "[ measure ]" lines; asserts only loose bounds (shared CI machines).
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <thread>

#include "api/crypto.hpp"
#include "api/engine_validators.hpp"
#include "db/embedded_postgres.hpp"
#include "db/migrations.hpp"
#include "tests/integration/service_suite.hpp"

using namespace strapgrav;
using namespace std::chrono_literals;
using nlohmann::json;
using strapgrav::testing::Client;

namespace {

/// The service on a durable embedded PostgreSQL of its own (service_suite.hpp).
struct Bench : ::testing::Test, strapgrav::testing::ServiceSuite {
  static inline std::filesystem::path dir;
  static inline db::EmbeddedPostgres* pg = nullptr;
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
    service = new api::Service(*pool, so);  // the test runner's jobs (the upload bench has its own, validated)
    server::HttpOptions h;
    h.port = 0;
    h.max_connections = 512;
    http = new server::HttpServer(*service, h);
    http->start();
    start_workers(/*lease_s=*/30, /*heartbeat_s=*/1);
  }
  static void TearDownTestSuite() {
    stop_service();
    delete pg;
    std::filesystem::remove_all(dir);
  }
  /// A flight of a new campaign (the fixture's requests).
  static std::int64_t flight(Client& c) { return make_flight(c, make_campaign(c)); }
};

/// An IMU CSV of at least `n` bytes as a navigation-grade IMU writes it at
/// 200 Hz: strapgrav's columns, increments with 9-10 significant digits and
/// a temperature, so that the engine's reader checks every row.
std::string imu_csv(std::size_t n) {
  std::string s = "time_s,dvx_mps,dvy_mps,dvz_mps,dthx_rad,dthy_rad,dthz_rad,temp_c\n";
  s.reserve(n + 256);
  char buf[32];
  auto put = [&](double v, std::chars_format f, int precision) {
    auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v, f, precision);
    s.append(buf, end);
  };
  for (std::size_t k = 1; s.size() < n; ++k) {
    const double t = static_cast<double>(k) * 0.005;
    put(t, std::chars_format::fixed, 3);
    const double w = 1e-4 * std::sin(0.7 * t);
    for (double v : {1e-4 * w, 2e-5 + w, -0.04903325 + 1e-3 * w})
      s.push_back(','), put(v, std::chars_format::scientific, 9);
    for (double v : {3e-7 + w, -2e-7 + 0.5 * w, 1e-7 - w})
      s.push_back(','), put(v, std::chars_format::scientific, 9);
    s.push_back(',');
    put(21.0 + 1e-4 * t, std::chars_format::fixed, 3);
    s.push_back('\n');
  }
  return s;
}

}  // namespace

TEST_F(Bench, UploadThroughputOnLoopback) {
  // The service as `serve` runs it: the engine's validators read every upload.
  api::ServiceOptions so;
  so.max_upload_bytes = 2ull << 30;
  api::Service validated(*pool, so, api::engine_validators());
  server::HttpOptions h;
  h.port = 0;
  server::HttpServer validated_http(validated, h);
  validated_http.start();
  Client c(validated_http.port(), token);
  const std::int64_t fid = flight(c);
  // 64 MiB in the test suite (a bounded form: the figure is the benchmark's,
  // `bash deploy/bench.sh service`, which sends 256 MiB).
  const std::size_t mib = std::getenv("STRAPGRAV_BENCH_MIB") ? std::strtoul(std::getenv("STRAPGRAV_BENCH_MIB"), nullptr, 10) : 64;
  const std::string data = imu_csv(mib << 20);
  double best = 0;
  for (int run = 0; run < 2; ++run) {
    std::string body = data;
    body[body.size() - 2] = static_cast<char>('1' + run);  // a new file each run (not the idempotent no-op): the last temperature's last digit
    // Sent as a file client sends it (curl --upload-file: the head, then the
    // file from memory in 64-KiB writes), not copied into a request object
    // first: the figure is the service's, not the test client's.
    const std::string head = "PUT /v1/flights/" + std::to_string(fid) + "/imu HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                             "Authorization: Bearer " + token + "\r\nContent-Length: " +
                             std::to_string(body.size()) + "\r\n\r\n";
    auto t0 = std::chrono::steady_clock::now();
    auto stream = Client::raw(validated_http.port());
    boost::asio::write(stream, boost::asio::buffer(head));
    for (std::size_t at = 0; at < body.size(); at += 64 << 10)
      boost::asio::write(stream, boost::asio::buffer(body.data() + at, std::min<std::size_t>(64 << 10, body.size() - at)));
    auto r = Client::read_reply(stream);
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(r.status, 201) << r.body;
    EXPECT_EQ(r.json()["sha256"], api::sha256_hex(body));
    double mbs = static_cast<double>(body.size()) / 1e6 / s;
    best = std::max(best, mbs);
    std::cout << "[ measure ] upload " << mib << " MiB: " << s << " s = " << mbs
              << " MB/s (IMU CSV validated by the engine's reader; loopback, durable embedded PostgreSQL, SHA-256 of file and chunks)\n";
  }
  std::cout << "[ measure ] validated upload throughput best " << best << " MB/s (target >= 100)\n";
  EXPECT_GT(best, 5.0);  // loose: CI machines are shared; the figure is the report
  validated_http.stop();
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
