// Soak (issue 13, "Prove it"; CTest label "long"): a real `strapgrav serve`
// child on its embedded PostgreSQL with its two in-process workers, loaded
// for STRAPGRAV_SOAK_S seconds (default 45; STRAPGRAV_LONG=1: 600) by
// - uploaders PUTting the IMU and GNSS CSV of a short simulated flight again
//   and again, each file twice in a row (the second an identical re-upload:
//   200 no-op) and then changed; two uploaders share one flight, so their
//   PUTs of one file collide (the documented 409),
// - job submitters queueing processing jobs on both flights (at most two
//   open each) and cancelling every third,
// - pollers reading a job, a flight's jobs, the campaign's flights and
//   closures, and the results (gravity?format=csv, closure).
// Every answer must be one the API documents for that request; any other
// status, connection error or job failure fails the test, quoting the first
// few. Once a second the test samples the serve process's resident set and
// open descriptors (/proc) and the database's client backends
// (pg_stat_activity); the first third of the run is the warm-up. It asserts
// no growth after the warm-up and prints "[ measure ]" lines.
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "api/crypto.hpp"
#include "api/service.hpp"
#include "db/embedded_postgres.hpp"
#include "db/pool.hpp"
#include "tests/integration/child_process.hpp"
#include "tests/integration/http_client.hpp"
#include "tests/integration/process_sample.hpp"
#include "tests/integration/request_stats.hpp"

using namespace strapgrav;
using namespace std::chrono_literals;
using namespace strapgrav::testing;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr int kUploaders = 3;   ///< two on flight 0 (their PUTs collide), one alone on flight 1
constexpr int kSubmitters = 2;  ///< one per flight
constexpr int kPollers = 4;
constexpr std::size_t kOpenJobsPerSubmitter = 2;  ///< a submitter waits while this many of its jobs are open
constexpr int kCancelEvery = 3;           ///< every third job is cancelled right after it is queued
constexpr auto kUploadPause = 200ms;      ///< between two PUTs of one uploader (leaves CPU to the jobs)
constexpr auto kPollPause = 50ms;         ///< between two GETs of one poller
constexpr double kRssGrowth = 1.05;       ///< issue 13: RSS growth < 5 % after the warm-up
constexpr long kFdSlack = 4;              ///< descriptors the end may hold above the warm-up's (a job's pipe and log)
/// Client backends `serve --workers 2` may hold: its pool's bound (http threads 4 + 2 per worker + 4,
/// server/cli/cmd_serve.cpp) and the workers' notification listener (server/service/worker_pool.cpp).
/// The pool opens connections lazily, so the count may rise after the warm-up up to this bound, never past it.
constexpr long kServeBackends = 4 + 2 * 2 + 4 + 1;
constexpr std::size_t kEndSamples = 5;    ///< the load's last samples (seconds) whose maximum is its end

/// The load's length: STRAPGRAV_SOAK_S, else 600 s with STRAPGRAV_LONG=1, else 45 s (CI).
double soak_seconds() {
  if (const char* s = std::getenv("STRAPGRAV_SOAK_S")) return std::max(6.0, std::atof(s));
  if (const char* l = std::getenv("STRAPGRAV_LONG"); l && std::string(l) == "1") return 600.0;
  return 45.0;
}

/// A short flight that processes to one line and a closure: 50 Hz, 2-minute
/// parked periods, one 16-km line (line detection keeps 120 s of it; a
/// cut-down tests/data/short_survey.json).
const char* const kScenario = R"({"name": "soak", "seed": 7, "start_gps_s": 1047384000, "imu_rate_hz": 50,
  "airport": {"static_pre_s": 120, "static_post_s": 120, "taxi_m": 100},
  "pattern": {"start_lat_deg": 50.01, "start_lon_deg": 10.01, "lines": 1, "length_km": 16, "spacing_km": 12,
              "ties": 0, "altitude_m": 500, "run_in_km": 2},
  "gravity_field": {"origin_lat_deg": 50.1, "origin_lon_deg": 10.1, "extent_km": 40}})";

/// `text` with the last digit of its first data row changed (still a valid file; another SHA-256).
std::string changed(std::string text) {
  const std::size_t row_end = text.find('\n', text.find('\n') + 1);
  const std::size_t at = text.find_last_of("0123456789", row_end);
  text[at] = static_cast<char>('0' + (text[at] - '0' + 1) % 10);
  return text;
}

/// One second's sample of the serve process and the database.
struct Sample {
  double t_s = 0;      ///< since the load started
  long rss_kib = 0;    ///< serve's VmRSS
  long fds = 0;        ///< serve's open descriptors
  long backends = 0;   ///< client backends other than the test's own
};

/// The largest `field` over samples [from, to).
long max_of(const std::vector<Sample>& v, std::size_t from, std::size_t to, long Sample::*field) {
  long m = 0;
  for (std::size_t i = from; i < to && i < v.size(); ++i) m = std::max(m, v[i].*field);
  return m;
}

/// KiB as MiB, for the measure lines.
double mib(long kib) { return static_cast<double>(kib) / 1024.0; }

/// One file of a flight as the uploaders send it: two variants.
struct FileVariants {
  std::string kind;         ///< imu | gnss
  std::string body[2];      ///< the simulated file and a changed copy
  std::string sha256[2];    ///< their SHA-256 (hex)
};

/// A job a submitter queued.
struct QueuedJob {
  std::int64_t id = 0;
  bool cancelled = false;   ///< cancel was requested (202)
  std::string state;        ///< last state seen
};

class Soak : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/sgsoak-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    ::chmod(tmpl, 0755);
    dir = tmpl;
    ASSERT_NO_FATAL_FAILURE(simulate_flight());
    ASSERT_NO_FATAL_FAILURE(start_serve());
    ASSERT_NO_FATAL_FAILURE(make_campaign());
  }
  void TearDown() override {
    pool.reset();
    if (serve > 0) {
      ::kill(serve, SIGTERM);
      EXPECT_EQ(wait_exit(serve, 60s), 0) << "serve did not stop cleanly";
    }
    std::error_code ec;
    if (!HasFailure()) fs::remove_all(dir, ec);  // kept for serve.log when something failed
  }

  /// `strapgrav simulate` of kScenario; the two variants of each file and the job config.
  void simulate_flight() {
    std::ofstream(dir / "scenario.json") << kScenario;
    ASSERT_EQ(run_to_exit({STRAPGRAV_EXE, "simulate", "--scenario", (dir / "scenario.json").string(), "--out",
                           (dir / "sim").string(), "--quiet"}),
              0);
    for (const char* kind : {"imu", "gnss"}) {
      FileVariants f;
      f.kind = kind;
      f.body[0] = read_whole(dir / "sim" / (f.kind + ".csv"));
      ASSERT_FALSE(f.body[0].empty()) << kind;
      f.body[1] = changed(f.body[0]);
      for (int v = 0; v < 2; ++v) f.sha256[v] = api::sha256_hex(f.body[v]);
      ASSERT_NE(f.sha256[0], f.sha256[1]);
      files.push_back(std::move(f));
    }
    job_config = json::parse(read_whole(dir / "sim" / "config.json"));
    std::cout << "[ measure ] flight files: imu.csv " << files[0].body[0].size() << " B, gnss.csv "
              << files[1].body[0].size() << " B\n";
  }
  /// `strapgrav serve` with its embedded PostgreSQL and two workers; the test's own connection and a crew token.
  void start_serve() {
    const fs::path data = dir / "data";
    serve = spawn_logged({STRAPGRAV_EXE, "serve", "--data", data.string(), "--listen", "127.0.0.1:0", "--workers", "2",
                          "--port-file", (dir / "port").string()},
                         dir / "serve.log");
    port = wait_port(dir / "port", 90s);
    ASSERT_NE(port, 0) << "serve did not start:\n" << read_whole(dir / "serve.log");
    pool = std::make_unique<db::Pool>(db::EmbeddedPostgres::conninfo_for(data), 1);
    token = api::create_token(*pool->acquire(), api::Role::Crew, "soak", "soak test");
  }
  /// A campaign with two flights, each holding the first variant of both files.
  void make_campaign() {
    Client c(port, token);
    Reply k = c.post("/v1/campaigns", {{"name", "soak"}, {"imu", {{"model", "sim"}, {"serial", "SIM"}}},
                                       {"lever_arm_m", job_config["lever_arm_m"]}});
    ASSERT_EQ(k.status, 201) << k.body;
    campaign = "/v1/campaigns/" + std::to_string(k.json().value("id", 0));
    for (int i = 0; i < 2; ++i) {
      Reply f = c.post(campaign + "/flights", {{"name", "F" + std::to_string(i)}, {"date", "2013-03-1" + std::to_string(i)}});
      ASSERT_EQ(f.status, 201) << f.body;
      flights.push_back("/v1/flights/" + std::to_string(f.json().value("id", 0)));
      for (const FileVariants& file : files) {
        Reply u = c.send("PUT", flights.back() + "/" + file.kind, file.body[0]);
        ASSERT_EQ(u.status, 201) << u.body;
      }
    }
  }

  /// Sends one request, times it as `kind`, and checks its status is one of `expected`.
  Reply timed(Client& c, const std::string& kind, const std::string& method, const std::string& target,
              const std::vector<int>& expected, const std::string& body = {},
              const std::map<std::string, std::string>& headers = {}) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t broken = c.broken_connections();
    Reply r;
    try {
      r = c.send(method, target, body, headers);
    } catch (const std::exception& e) {
      stats.fail(kind, method + " " + target + ": connection error: " + e.what());
      return r;
    }
    stats.record(kind, ms_since(t0));
    if (c.broken_connections() != broken) stats.fail(kind, method + " " + target + ": connection broken (retried)");
    if (std::find(expected.begin(), expected.end(), r.status) == expected.end())
      stats.fail(kind, method + " " + target + ": " + std::to_string(r.status) + " " + r.body);
    return r;
  }

  void upload_loop(int who);
  void submit_loop(int who);
  void poll_loop(int who);
  void sample_loop();
  void drain_jobs();

  fs::path dir;
  pid_t serve = -1;
  unsigned short port = 0;
  std::unique_ptr<db::Pool> pool;  ///< the test's own connection (tokens, pg_stat_activity)
  std::string token, campaign;
  std::vector<std::string> flights;  ///< "/v1/flights/ID"
  std::vector<FileVariants> files;   ///< imu, gnss
  json job_config;                   ///< simulate's config.json

  RequestStats stats;
  std::atomic<bool> stop{false};
  std::atomic<bool> quiet{false};  ///< the load threads wait (park) at their next step
  std::atomic<int> parked{0};      ///< load threads waiting
  /// Waits here while the load is paused for a quiet measurement.
  void park() {
    if (!quiet) return;
    ++parked;
    while (quiet && !stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    --parked;
  }
  /// serve's RSS with nothing in flight: every load thread parked, no job
  /// queued or running, and a trim period (memory_trimmer: 2 s) passed.
  long quiet_rss_kib();
  std::chrono::steady_clock::time_point load_start;
  std::mutex m;  ///< guards jobs and samples
  std::vector<QueuedJob> jobs;
  std::vector<Sample> samples;
  std::atomic<bool> has_result[2] = {false, false};  ///< a job of flight i succeeded
  std::atomic<int> stored_variant_conflicts{0};      ///< 409s of the shared flight's uploads
};

/// PUTs of both files, each variant twice in a row. Alone on its flight an
/// uploader knows the answer: 200 `unchanged` for the repeat, 201 otherwise,
/// with the SHA-256 of what it sent; on the shared flight a collision is 409.
void Soak::upload_loop(int who) {
  Client c(port, token);
  const int flight = who == kUploaders - 1 ? 1 : 0;
  const bool alone = flight == 1;
  int stored[2] = {0, 0};  // variant on the server (alone only); both flights start with variant 0
  for (long round = 0; !stop; ++round) {
    for (std::size_t k = 0; k < files.size() && !stop; ++k) {
      park();
      const FileVariants& f = files[k];
      const int v = static_cast<int>((round / 2) % 2);
      const std::vector<int> ok = alone ? std::vector<int>{stored[k] == v ? 200 : 201} : std::vector<int>{200, 201, 409};
      Reply r = timed(c, "PUT " + f.kind, "PUT", flights[flight] + "/" + f.kind, ok, f.body[v]);
      if (r.status == 409) {
        ++stored_variant_conflicts;
        if (r.code() != "conflict") stats.fail("PUT " + f.kind, "409 of another kind: " + r.body);
      } else if (r.status / 100 == 2) {
        if (r.json().value("sha256", "") != f.sha256[v]) stats.fail("PUT " + f.kind, "wrong sha256: " + r.body);
        if (r.json().value("unchanged", false) != (r.status == 200)) stats.fail("PUT " + f.kind, "unchanged flag: " + r.body);
        stored[k] = v;
      }
      std::this_thread::sleep_for(kUploadPause);
    }
  }
}

/// Queues jobs on its flight (every kCancelEvery-th cancelled at once) and
/// follows them with GET /v1/jobs/{id}, keeping at most kOpenJobsPerSubmitter open.
void Soak::submit_loop(int who) {
  Client c(port, token);
  const std::string& flight = flights[static_cast<std::size_t>(who % 2)];
  std::vector<QueuedJob> open;
  for (int n = 0; !stop; ++n) {
    park();
    Reply q = timed(c, "POST job", "POST", flight + "/jobs", {202}, json{{"config", job_config}}.dump(),
                    {{"Content-Type", "application/json"}});
    if (q.status == 202) {
      QueuedJob j;
      j.id = q.json().value("job_id", std::int64_t{0});
      if (n % kCancelEvery == kCancelEvery - 1) {
        // 409 job_finished when it ended first (openapi: /v1/jobs/{jid}/cancel).
        Reply x = timed(c, "POST cancel", "POST", "/v1/jobs/" + std::to_string(j.id) + "/cancel", {202, 409});
        j.cancelled = x.status == 202;
        if (x.status == 409 && x.code() != "job_finished") stats.fail("POST cancel", x.body);
      }
      open.push_back(j);
    }
    while (open.size() >= kOpenJobsPerSubmitter && !stop) {
      for (auto it = open.begin(); it != open.end();) {
        Reply s = timed(c, "GET job (submitter)", "GET", "/v1/jobs/" + std::to_string(it->id), {200});
        it->state = s.json().is_object() ? s.json().value("state", "") : "";
        const bool final = it->state == "succeeded" || it->state == "failed" || it->state == "cancelled";
        if (it->state == "failed" || (it->state == "cancelled" && !it->cancelled))
          stats.fail("job", s.body);
        if (it->state == "succeeded") has_result[who % 2] = true;
        if (!final) {
          ++it;
          continue;
        }
        std::lock_guard lock(m);
        jobs.push_back(*it);
        it = open.erase(it);
      }
      if (!open.empty()) std::this_thread::sleep_for(200ms);
    }
  }
  std::lock_guard lock(m);
  for (const QueuedJob& j : open) jobs.push_back(j);  // still open: drain_jobs() waits for them
}

/// GETs in turn: the latest job, each flight's jobs, the campaign's flights
/// and closures, each flight's gravity CSV and closure (404 only while no job
/// of the flight has succeeded).
void Soak::poll_loop(int who) {
  Client c(port, token);
  for (long n = who; !stop; ++n) {
    park();
    const std::size_t fl = static_cast<std::size_t>(n / 6) % flights.size();
    switch (n % 6) {
      case 0: {
        std::int64_t id = 0;
        {
          std::lock_guard lock(m);
          if (!jobs.empty()) id = jobs.back().id;
        }
        if (id > 0) timed(c, "GET job", "GET", "/v1/jobs/" + std::to_string(id), {200});
        break;
      }
      case 1: timed(c, "GET flight jobs", "GET", flights[fl] + "/jobs", {200}); break;
      case 2: timed(c, "GET campaign flights", "GET", campaign + "/flights", {200}); break;
      case 3: timed(c, "GET campaign closures", "GET", campaign + "/closures", {200}); break;
      case 4:
      case 5: {
        const bool before = has_result[fl];
        const std::string what = n % 6 == 4 ? "gravity?format=csv" : "closure";
        Reply r = timed(c, "GET " + what, "GET", flights[fl] + "/" + what, before ? std::vector<int>{200} : std::vector<int>{200, 404});
        if (r.status == 200 && n % 6 == 4 && r.body.rfind("time_s,", 0) != 0)
          stats.fail("GET gravity", "not gravity.csv: " + r.body.substr(0, 200));
        break;
      }
    }
    std::this_thread::sleep_for(kPollPause);
  }
}

/// Once a second: serve's RSS and descriptors, the client backends.
void Soak::sample_loop() {
  auto next = std::chrono::steady_clock::now();
  while (!stop) {
    Sample s;
    s.t_s = ms_since(load_start) / 1000.0;
    s.rss_kib = rss_kib(serve);
    s.fds = open_fds(serve);
    try {
      s.backends = pool->acquire()
                       ->exec("SELECT count(*) FROM pg_stat_activity WHERE backend_type = 'client backend'"
                              " AND pid <> pg_backend_pid()")
                       .int64(0, 0);
    } catch (const std::exception& e) {
      stats.fail("pg_stat_activity", e.what());
    }
    {
      std::lock_guard lock(m);
      samples.push_back(s);
    }
    next += 1s;
    std::this_thread::sleep_until(next);
  }
}

long Soak::quiet_rss_kib() {
  const int load_threads = kUploaders + kSubmitters + kPollers;
  if (!stop) {
    quiet = true;
    EXPECT_TRUE(eventually([&] { return parked == load_threads; }, 60s)) << parked << " of " << load_threads << " parked";
  }
  EXPECT_TRUE(eventually([&] {
    return pool->acquire()->exec("SELECT count(*) FROM jobs WHERE state IN ('queued', 'running')").int64(0, 0) == 0;
  }, 60s)) << "jobs still queued or running";
  std::this_thread::sleep_for(3s);
  const long rss = rss_kib(serve);
  quiet = false;
  return rss;
}

/// Every queued job reached a final state: succeeded, or cancelled when asked.
void Soak::drain_jobs() {
  Client c(port, token);
  int succeeded = 0, cancelled = 0;
  for (QueuedJob& j : jobs) {
    eventually([&] {
      j.state = c.get("/v1/jobs/" + std::to_string(j.id)).json().value("state", "");
      return j.state == "succeeded" || j.state == "failed" || j.state == "cancelled";
    }, 60s);
    succeeded += j.state == "succeeded";
    cancelled += j.state == "cancelled";
    EXPECT_TRUE(j.state == "succeeded" || (j.state == "cancelled" && j.cancelled)) << "job " << j.id << ": " << j.state;
  }
  std::cout << "[ measure ] jobs: " << jobs.size() << " queued, " << succeeded << " succeeded, " << cancelled
            << " cancelled (" << std::count_if(jobs.begin(), jobs.end(), [](const QueuedJob& j) { return j.cancelled; })
            << " cancel requests answered 202)\n";
  EXPECT_GT(succeeded, 0);
}

}  // namespace

TEST_F(Soak, ConcurrentUploadsJobsAndPollersLeakNothing) {
  const double soak_s = soak_seconds();
  load_start = std::chrono::steady_clock::now();
  std::vector<std::thread> threads;
  threads.emplace_back([this] { sample_loop(); });
  for (int i = 0; i < kUploaders; ++i) threads.emplace_back([this, i] { upload_loop(i); });
  for (int i = 0; i < kSubmitters; ++i) threads.emplace_back([this, i] { submit_loop(i); });
  for (int i = 0; i < kPollers; ++i) threads.emplace_back([this, i] { poll_loop(i); });
  // The leak check compares serve's RSS at two quiet moments, after the
  // warm-up (the first third) and after the load: under load it moves by
  // several MiB from second to second (each running upload holds a few
  // 1-MiB chunk buffers, each fetching job one), which says nothing of a leak.
  std::this_thread::sleep_until(load_start + std::chrono::milliseconds(static_cast<long>(soak_s * 1000 / 3)));
  const long rss_warm_quiet = quiet_rss_kib();
  std::this_thread::sleep_until(load_start + std::chrono::milliseconds(static_cast<long>(soak_s * 1000)));
  stop = true;
  for (auto& t : threads) t.join();  // each thread's Client closes its connection as it ends
  const double load_s = ms_since(load_start) / 1000.0;
  drain_jobs();
  const long rss_end_quiet = quiet_rss_kib();

  // The phases: the warm-up is the first third of the load. The resident
  // set moves by several MiB from one second to the next (each running
  // upload holds a few 1-MiB chunk buffers, each fetching job one), so a
  // phase's RSS is the maximum of its samples: the warm-up's over its second
  // half, the end's over the last kEndSamples seconds; a leak raises both
  // the floor and the peaks, a peak alone does not decide.
  std::size_t warm_end = 0;
  while (warm_end < samples.size() && samples[warm_end].t_s < soak_s / 3.0) ++warm_end;
  ASSERT_GE(warm_end, 2u);
  ASSERT_GE(samples.size(), warm_end + kEndSamples);
  const long rss_start = samples.front().rss_kib;
  const long rss_warm = max_of(samples, warm_end / 2, warm_end, &Sample::rss_kib);
  const long rss_end = max_of(samples, samples.size() - kEndSamples, samples.size(), &Sample::rss_kib);
  const long fds_warm = samples[warm_end - 1].fds;
  const long backends_warm = max_of(samples, 0, warm_end, &Sample::backends);
  const long backends_load = max_of(samples, 0, samples.size(), &Sample::backends);
  // Idle: the test's connections are closed; serve closes its side on reading the end.
  long fds_end = open_fds(serve);
  eventually([&] { return (fds_end = open_fds(serve)) <= fds_warm + kFdSlack; }, 5s);
  const long backends_end = pool->acquire()
                                ->exec("SELECT count(*) FROM pg_stat_activity WHERE backend_type = 'client backend'"
                                       " AND pid <> pg_backend_pid()")
                                .int64(0, 0);

  std::cout << "[ measure ] load " << load_s << " s: " << kUploaders << " uploaders, " << kSubmitters
            << " job submitters, " << kPollers << " pollers; " << stored_variant_conflicts
            << " PUTs answered 409 (collision on the shared flight)\n"
            << stats.report() << "[ measure ] serve RSS: start " << mib(rss_start) << " MiB, after warm-up "
            << mib(rss_warm) << " MiB, end " << mib(rss_end) << " MiB ("
            << 100.0 * (static_cast<double>(rss_end) / static_cast<double>(rss_warm) - 1.0) << " %)\n"
            << "[ measure ] serve fds: start " << samples.front().fds << ", after warm-up " << fds_warm
            << ", load max " << max_of(samples, 0, samples.size(), &Sample::fds) << ", end (idle) " << fds_end << "\n"
            << "[ measure ] client backends: after warm-up (max) " << backends_warm << ", load max " << backends_load
            << ", end " << backends_end << " (bound " << kServeBackends << ")\n"
            << "[ measure ] serve RSS every 5 s (MiB):";
  for (std::size_t i = 0; i < samples.size(); i += 5) std::cout << " " << samples[i].rss_kib / 1024;
  std::cout << "\n";

  EXPECT_EQ(stats.failures(), 0u) << "unexpected answers, the first ones:\n" << stats.first_failures();
  std::cout << "[ measure ] serve RSS at rest: after the warm-up " << mib(rss_warm_quiet) << " MiB, after the load "
            << mib(rss_end_quiet) << " MiB ("
            << 100.0 * (static_cast<double>(rss_end_quiet) / static_cast<double>(rss_warm_quiet) - 1.0) << " %)\n";
  EXPECT_LE(static_cast<double>(rss_end_quiet), kRssGrowth * static_cast<double>(rss_warm_quiet));
  EXPECT_LE(fds_end, fds_warm + kFdSlack);
  EXPECT_LE(backends_load, kServeBackends);
  EXPECT_LE(backends_end, backends_load);
  for (const char* kind : {"PUT imu", "PUT gnss", "POST job", "GET job", "GET gravity?format=csv"})
    EXPECT_GT(stats.count(kind), 0u) << kind;
  // The service logs every 5xx and every job failure ("error" / "warn" lines).
  std::istringstream log(read_whole(dir / "serve.log"));
  int bad_lines = 0;
  for (std::string line; std::getline(log, line);)
    if (line.find(" error ") != std::string::npos || line.find(" warn ") != std::string::npos)
      if (++bad_lines <= 5) ADD_FAILURE() << "serve.log: " << line;
  EXPECT_EQ(bad_lines, 0);
}

int main(int argc, char** argv) {
  ::signal(SIGPIPE, SIG_IGN);  // a PUT refused mid-body (409) meets a closed connection
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
