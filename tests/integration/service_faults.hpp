/**
 * @file service_faults.hpp
 * @brief The fixture of the fault-injection tests (test_pg_restart,
 *        test_net_faults): a directory, `strapgrav serve` and worker
 *        processes (sg_test_worker), the test's pool on the service
 *        database, and the checks that hold after every fault: a job
 *        completed exactly once, an upload complete with the SHA-256 of the
 *        file sent, no text of the database's in answers or logs.
 */
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include "api/crypto.hpp"
#include "api/service.hpp"
#include "db/embedded_postgres.hpp"
#include "db/job_queue.hpp"
#include "db/pool.hpp"
#include "db/postmaster_pid.hpp"
#include "db/uploads.hpp"
#include "tests/integration/child_process.hpp"
#include "tests/integration/http_client.hpp"


namespace strapgrav::testing {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;


/// Texts of the database's own that must never reach a response body or the service log.
const char* const kServerTexts[] = {"duplicate key", "Key (", "DETAIL", "INSERT INTO", "UPDATE jobs SET",
                                    "SELECT ", "$1", "server closed", "terminating connection",
                                    "connection to server"};

inline void expect_no_server_text(const std::string& text, const std::string& what) {
  for (const char* t : kServerTexts) EXPECT_EQ(text.find(t), std::string::npos) << "'" << t << "' in " << what << ":\n" << text;
}

/// How often `needle` occurs in `text`.
inline int occurrences(const std::string& text, const std::string& needle) {
  int n = 0;
  for (auto p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
  return n;
}

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// A valid imu.csv of about `bytes` bytes (100 Hz, level and at rest).
inline std::string imu_file(std::size_t bytes) {
  std::string s = "time_s,dvx_mps,dvy_mps,dvz_mps,dthx_rad,dthy_rad,dthz_rad\n";
  for (long i = 1; s.size() < bytes; ++i)
    s += std::to_string(i / 100) + "." + std::to_string(100 + i % 100).substr(1) + ",0.001,0,-0.098,0,0,0\n";
  return s;
}

/// One test's directory, service processes and view of the database (see the file comment).
class ServiceFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/sgpgr-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    ::chmod(tmpl, 0755);
    dir = tmpl;
  }
  void TearDown() override {
    std::vector<pid_t> all = {worker, serve};
    all.insert(all.end(), others.begin(), others.end());
    for (pid_t p : all) {
      if (p <= 0) continue;
      ::kill(p, SIGKILL);
      wait_exit(p, 30s);
    }
    pool.reset();
    external.reset();
    std::error_code ec;
    if (!HasFailure()) fs::remove_all(dir, ec);  // kept for the logs when something failed
  }

  /**
   * Starts `strapgrav serve` with `extra` arguments, behind the command
   * `prefix` (e.g. `ip netns exec NS`, which execs it: the pid is serve's);
   * returns once it listens.
   */
  void start_serve(const std::vector<std::string>& extra, const std::vector<std::string>& prefix = {}) {
    fs::remove(dir / "port");
    std::vector<std::string> argv = prefix;
    argv.insert(argv.end(), {STRAPGRAV_EXE, "serve", "--listen", "127.0.0.1:0", "--workers", "0",
                                     "--port-file", (dir / "port").string()});
    argv.insert(argv.end(), extra.begin(), extra.end());
    serve = spawn_logged(argv, dir / "serve.log");
    port = wait_port(dir / "port", 90s);
    ASSERT_NE(port, 0) << "serve did not start:\n" << read_whole(dir / "serve.log");
  }
  /// The test's pool on the service database, a crew token and a flight.
  void connect_and_make_flight(const std::string& conninfo) {
    pool = std::make_unique<db::Pool>(conninfo, 4);
    token = api::create_token(*pool->acquire(), api::Role::Crew, "org", "faults");
    Client c(port, token);
    Reply k = c.post("/v1/campaigns", {{"name", "survey"}, {"imu", {{"model", "m"}, {"serial", "s"}}},
                                       {"lever_arm_m", {0.0, 0.0, 0.0}}});
    ASSERT_EQ(k.status, 201) << k.body;
    Reply f = c.post("/v1/campaigns/" + std::to_string(k.json().value("id", 0)) + "/flights",
                     {{"name", "F1"}, {"date", "2024-06-01"}, {"reference", json::array()}});
    ASSERT_EQ(f.status, 201) << f.body;
    flight = f.json().value("id", std::int64_t{0});
  }
  /// A worker process (tests/integration/sg_test_worker) with a long lease; returns once ready.
  void start_worker(const std::string& conninfo) { worker = start_worker_named(conninfo, "worker", "20", "0.5"); }
  /**
   * A worker process `name` (its output in dir/name.out, its log in
   * dir/name.log, its runs in dir/runs) with the lease and heartbeat
   * period given (seconds), behind the command `prefix` (e.g. `ip netns
   * exec NS`); returns its pid once it is ready (-1 and a failure when not).
   */
  pid_t start_worker_named(const std::string& conninfo, const std::string& name, const std::string& lease_s,
                           const std::string& heartbeat_s, const std::vector<std::string>& prefix = {}) {
    const fs::path out = dir / (name + ".out");
    std::vector<std::string> argv = prefix;
    argv.insert(argv.end(), {SG_TEST_WORKER, conninfo, lease_s, heartbeat_s, (dir / "runs").string()});
    const pid_t pid = ::fork();
    if (pid == 0) {
      int log = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      int err = ::open((dir / (name + ".log")).c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(log, 1);
      ::dup2(err, 2);
      std::vector<char*> a;
      for (auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
      a.push_back(nullptr);
      ::execv(a[0], a.data());
      ::_exit(127);
    }
    if (name != "worker") others.push_back(pid);
    const bool ready = eventually([&] { return read_whole(out).rfind("ready", 0) == 0; }, 60s);
    EXPECT_TRUE(ready) << name << " did not start:\n" << read_whole(dir / (name + ".log"));
    return ready ? pid : -1;
  }
  /// The executions of `job` in the runs file: (attempt, pid) of each.
  std::vector<std::pair<int, pid_t>> executions_of(std::int64_t job) const {
    std::ifstream runs(dir / "runs");
    std::vector<std::pair<int, pid_t>> out;
    std::int64_t j = 0;
    int attempt = 0;
    pid_t pid = 0;
    while (runs >> j >> attempt >> pid)
      if (j == job) out.emplace_back(attempt, pid);
    return out;
  }
  /// Queues a test-runner job of `duration_s` on the flight; returns once it runs with progress written.
  std::int64_t start_job(double duration_s) {
    db::JobQueue q(*pool);
    db::JobSpec s;
    s.flight_id = flight;
    s.org = "org";
    s.config_json = json{{"test_duration_s", duration_s}, {"rows", 20}}.dump();
    const std::int64_t id = q.enqueue(s);
    EXPECT_TRUE(eventually([&] {
      return scalar("SELECT (state = 'running' AND progress > 0)::int FROM jobs WHERE id = " + std::to_string(id)) == 1;
    }, 30s)) << "the job did not start";
    return id;
  }
  /// An integer the database answers (-1 while it cannot).
  std::int64_t scalar(const std::string& sql) {
    try {
      return pool->acquire()->exec(sql).int64(0, 0);
    } catch (const db::DbError&) {
      return -1;
    }
  }
  /**
   * Waits until a real request succeeds (GET /v1/campaigns 200) on a server
   * other than the killed one `dead_pid` (0: any); returns the seconds it
   * took from `t0`, or fails the test. Right after a SIGKILL the old
   * backends may still answer for a moment: they do not count.
   */
  double wait_recovered(std::chrono::steady_clock::time_point t0, pid_t dead_pid = 0) {
    Client c(port, token);
    const fs::path pid_file = data_dir / "pg" / "postmaster.pid";
    const bool ok = eventually([&] {
      if (dead_pid > 0) {
        std::ifstream in(pid_file);
        pid_t now = 0;
        if (!(in >> now) || now == dead_pid || !db::process_running(now)) return false;
      }
      try {
        return c.get("/v1/campaigns").status == 200;
      } catch (const std::exception&) {
        return false;
      }
    }, 90s);
    EXPECT_TRUE(ok) << "the service did not recover:\n" << read_whole(dir / "serve.log");
    return seconds_since(t0);
  }
  /**
   * The job succeeded exactly once: one result set, written by attempt
   * `attempt` (1: the lease outlived the outage), which ran once.
   */
  void expect_completed_exactly_once(std::int64_t job, int attempt = 1) {
    const std::string id = std::to_string(job);
    ASSERT_TRUE(eventually([&] { return scalar("SELECT (state = 'succeeded')::int FROM jobs WHERE id = " + id) == 1; }, 90s))
        << "the job did not complete:\n" << read_whole(dir / "worker.log");
    EXPECT_EQ(scalar("SELECT count(*) FROM result_sets WHERE job_id = " + id), 1);
    EXPECT_EQ(scalar("SELECT count(*) FROM gravity_rows WHERE job_id = " + id), 20);
    EXPECT_EQ(scalar("SELECT attempt FROM jobs WHERE id = " + id), attempt);
    int executions = 0;
    for (const auto& [a, pid] : executions_of(job)) executions += a == attempt;
    EXPECT_EQ(executions, 1);
    if (attempt == 1) {
      EXPECT_EQ(executions_of(job).size(), 1u);
    }
  }
  /// Sends the rest of the flight's IMU upload (or all of it when nothing is stored) and checks the SHA-256.
  void complete_upload(const std::string& file) {
    Client c(port, token);
    const std::string path = "/v1/flights/" + std::to_string(flight) + "/imu";
    const json state = c.get(path).json();
    std::size_t from = 0;
    if (state.contains("partial") && state["partial"].is_object())
      from = state["partial"].value("received_bytes", std::size_t{0});
    Reply r = from == 0 ? c.send("PUT", path, file)
                        : c.send("PUT", path, file.substr(from),
                                 {{"Content-Range", "bytes " + std::to_string(from) + "-" + std::to_string(file.size() - 1) +
                                                        "/" + std::to_string(file.size())}});
    ASSERT_EQ(r.status, 201) << "resumed at " << from << ": " << r.body;
    EXPECT_EQ(r.json().value("sha256", ""), api::sha256_hex(file));
    expect_stored_upload(file);
    std::cout << "[ measure ] upload resumed at byte " << from << " of " << file.size() << "\n";
  }
  /// The flight's complete IMU upload holds `file`: its bytes read back chunk by chunk, and their SHA-256.
  void expect_stored_upload(const std::string& file) {
    const std::string sha = api::sha256_hex(file);
    auto h = pool->acquire();
    auto u = db::find_upload(*h, flight, "imu", "complete");
    ASSERT_TRUE(u.has_value());
    db::ChunkReader reader(*h, u->id);
    std::istream in(&reader);
    std::string stored((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(stored.size(), file.size());
    EXPECT_EQ(api::sha256_hex(stored), sha);
  }
  /**
   * Streams `file` as one PUT: the first `pause_at` bytes, then `fault()`
   * once at least `stored_before_fault` bytes are in the database, then the
   * rest (writes to a closed connection are ignored). Returns the reply
   * (status 0 when the connection closed without one).
   */
  Reply upload_with_fault(const std::string& file, std::size_t pause_at, std::int64_t stored_before_fault,
                          const std::function<void()>& fault) {
    auto s = Client::raw(port);
    const std::string head = "PUT /v1/flights/" + std::to_string(flight) + "/imu HTTP/1.1\r\nHost: x\r\n"
                             "Authorization: Bearer " + token + "\r\nContent-Length: " + std::to_string(file.size()) + "\r\n\r\n";
    boost::system::error_code ec;
    boost::asio::write(s.socket(), boost::asio::buffer(head), ec);
    boost::asio::write(s.socket(), boost::asio::buffer(file.data(), pause_at), ec);
    EXPECT_TRUE(eventually([&] {
      return scalar("SELECT coalesce(max(received_bytes), 0) FROM uploads WHERE state = 'partial' AND flight_id = " +
                    std::to_string(flight)) >= stored_before_fault;
    }, 30s)) << "the upload's first chunks were not stored";
    fault();
    boost::asio::write(s.socket(), boost::asio::buffer(file.data() + pause_at, file.size() - pause_at), ec);
    return Client::read_reply(s);
  }
  /// Kills the embedded postmaster with SIGKILL; returns its pid (`killed_at`: when).
  pid_t kill_postmaster(std::chrono::steady_clock::time_point& killed_at) {
    std::ifstream in(data_dir / "pg" / "postmaster.pid");
    pid_t pid = 0;
    in >> pid;
    EXPECT_GT(pid, 0);
    if (pid > 0) {
      EXPECT_EQ(::kill(pid, SIGKILL), 0);
    }
    killed_at = std::chrono::steady_clock::now();
    return pid;
  }

  fs::path dir;
  fs::path data_dir;  // serve's --data (the embedded cluster in data_dir/pg)
  pid_t serve = -1, worker = -1;
  std::vector<pid_t> others;  // further workers (start_worker_named), killed at the end
  unsigned short port = 0;
  std::unique_ptr<db::EmbeddedPostgres> external;
  std::unique_ptr<db::Pool> pool;
  std::string token;
  std::int64_t flight = 0;
};


}  // namespace strapgrav::testing
