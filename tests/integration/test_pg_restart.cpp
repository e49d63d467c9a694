// Fault injection against a real PostgreSQL (issue 13, defect 6):
// - `strapgrav serve` on its embedded cluster, the postmaster SIGKILL'd while
//   a job runs on a worker process and while an upload streams, then again
//   idle; then `serve` itself SIGKILL'd mid-upload and mid-job, and started
//   again;
// - `serve --db URL` on a server stopped with `pg_ctl stop -m fast` while a
//   job runs, and started again.
// After each: requests succeed again within seconds without a person, the
// job completes exactly once (one execution, one result set, its first
// attempt: the lease outlived the outage), every upload is complete with the
// SHA-256 of the file sent or absent, and no answer or log line quotes the
// database's text. Waits are event-driven with generous limits (the CI
// machine is a loaded 2-core box); the recovery times are printed.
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

using namespace strapgrav;
using namespace std::chrono_literals;
using namespace strapgrav::testing;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// Texts of the database's own that must never reach a response body or the service log.
const char* const kServerTexts[] = {"duplicate key", "Key (", "DETAIL", "INSERT INTO", "UPDATE jobs SET",
                                    "SELECT ", "$1", "server closed", "terminating connection",
                                    "connection to server"};

void expect_no_server_text(const std::string& text, const std::string& what) {
  for (const char* t : kServerTexts) EXPECT_EQ(text.find(t), std::string::npos) << "'" << t << "' in " << what << ":\n" << text;
}

/// How often `needle` occurs in `text`.
int occurrences(const std::string& text, const std::string& needle) {
  int n = 0;
  for (auto p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
  return n;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// A valid imu.csv of about `bytes` bytes (100 Hz, level and at rest).
std::string imu_file(std::size_t bytes) {
  std::string s = "time_s,dvx_mps,dvy_mps,dvz_mps,dthx_rad,dthy_rad,dthz_rad\n";
  for (long i = 1; s.size() < bytes; ++i)
    s += std::to_string(i / 100) + "." + std::to_string(100 + i % 100).substr(1) + ",0.001,0,-0.098,0,0,0\n";
  return s;
}

/// One test's directory, service processes and view of the database.
class PgRestart : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/sgpgr-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    ::chmod(tmpl, 0755);
    dir = tmpl;
  }
  void TearDown() override {
    for (pid_t p : {worker, serve}) {
      if (p <= 0) continue;
      ::kill(p, SIGKILL);
      wait_exit(p, 30s);
    }
    pool.reset();
    external.reset();
    std::error_code ec;
    if (!HasFailure()) fs::remove_all(dir, ec);  // kept for the logs when something failed
  }

  /// Starts `strapgrav serve` with `extra` arguments; returns once it listens.
  void start_serve(const std::vector<std::string>& extra) {
    fs::remove(dir / "port");
    std::vector<std::string> argv = {STRAPGRAV_EXE, "serve", "--listen", "127.0.0.1:0", "--workers", "0",
                                     "--port-file", (dir / "port").string()};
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
  void start_worker(const std::string& conninfo) {
    const fs::path out = dir / "worker.out";
    worker = ::fork();
    if (worker == 0) {
      int log = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      int err = ::open((dir / "worker.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(log, 1);
      ::dup2(err, 2);
      ::execl(SG_TEST_WORKER, SG_TEST_WORKER, conninfo.c_str(), "20", "0.5", (dir / "runs").c_str(),
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ASSERT_TRUE(eventually([&] { return read_whole(out).rfind("ready", 0) == 0; }, 60s)) << "worker did not start";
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
  /// The job succeeded exactly once: one execution (its first attempt), one result set.
  void expect_completed_exactly_once(std::int64_t job) {
    const std::string id = std::to_string(job);
    ASSERT_TRUE(eventually([&] { return scalar("SELECT (state = 'succeeded')::int FROM jobs WHERE id = " + id) == 1; }, 90s))
        << "the job did not complete:\n" << read_whole(dir / "worker.log");
    EXPECT_EQ(scalar("SELECT count(*) FROM result_sets WHERE job_id = " + id), 1);
    EXPECT_EQ(scalar("SELECT count(*) FROM gravity_rows WHERE job_id = " + id), 20);
    EXPECT_EQ(scalar("SELECT attempt FROM jobs WHERE id = " + id), 1);  // the lease outlived the outage
    std::ifstream runs(dir / "runs");
    std::int64_t j = 0;
    int attempt = 0, pid = 0, executions = 0;
    while (runs >> j >> attempt >> pid) executions += j == job;
    EXPECT_EQ(executions, 1);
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
    const std::string sha = api::sha256_hex(file);
    EXPECT_EQ(r.json().value("sha256", ""), sha);
    // The stored bytes themselves, read back chunk by chunk.
    auto h = pool->acquire();
    auto u = db::find_upload(*h, flight, "imu", "complete");
    ASSERT_TRUE(u.has_value());
    db::ChunkReader reader(*h, u->id);
    std::istream in(&reader);
    std::string stored((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(stored.size(), file.size());
    EXPECT_EQ(api::sha256_hex(stored), sha);
    std::cout << "[ measure ] upload resumed at byte " << from << " of " << file.size() << "\n";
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
  unsigned short port = 0;
  std::unique_ptr<db::EmbeddedPostgres> external;
  std::unique_ptr<db::Pool> pool;
  std::string token;
  std::int64_t flight = 0;
};

}  // namespace

TEST_F(PgRestart, EmbeddedPostmasterKilledMidJobAndMidUploadThenServeKilledMidJobAndMidUpload) {
  data_dir = dir / "data";
  const fs::path& data = data_dir;
  ASSERT_NO_FATAL_FAILURE(start_serve({"--data", data.string()}));
  const std::string conninfo = db::EmbeddedPostgres::conninfo_for(data);
  ASSERT_NO_FATAL_FAILURE(connect_and_make_flight(conninfo));
  ASSERT_NO_FATAL_FAILURE(start_worker(conninfo));
  const std::int64_t job = start_job(8.0);
  const std::string file = imu_file(6u << 20);

  // 1. SIGKILL of the postmaster while the job runs and the upload streams.
  std::chrono::steady_clock::time_point killed;
  pid_t dead = 0;
  const Reply cut = upload_with_fault(file, 3u << 20, 2 << 20, [&] { dead = kill_postmaster(killed); });
  const double first = wait_recovered(killed, dead);
  std::cout << "[ measure ] embedded postmaster SIGKILL'd mid-job and mid-upload: requests succeed again after "
            << first << " s\n";
  EXPECT_LT(first, 30.0);
  std::cout << "[ measure ] the upload cut by the kill was answered " << cut.status << " (0: connection closed)\n";
  EXPECT_TRUE(cut.status == 503 || cut.status == 0) << cut.status << " " << cut.body;
  if (cut.status == 503) {
    EXPECT_EQ(cut.code(), "unavailable");
    expect_no_server_text(cut.body, "the cut upload's answer");
  }
  ASSERT_NO_FATAL_FAILURE(complete_upload(file));
  expect_completed_exactly_once(job);

  // 2. Again, idle: the supervisor keeps watching after a restart.
  dead = kill_postmaster(killed);
  const double second = wait_recovered(killed, dead);
  std::cout << "[ measure ] embedded postmaster SIGKILL'd idle: requests succeed again after " << second << " s\n";
  EXPECT_LT(second, 30.0);

  // 3. SIGKILL of serve itself mid-upload: a new serve adopts the running
  //    cluster, and the upload resumes where its stored chunks end.
  const std::int64_t job2 = start_job(4.0);
  const std::string file2 = imu_file(5u << 20);
  upload_with_fault(file2, 3u << 20, 2 << 20, [&] {
    ::kill(serve, SIGKILL);
    EXPECT_EQ(wait_exit(serve, 30s), 128 + SIGKILL);
    serve = -1;
  });
  ASSERT_NO_FATAL_FAILURE(start_serve({"--data", data.string()}));
  ASSERT_NO_FATAL_FAILURE(complete_upload(file2));
  EXPECT_EQ(scalar("SELECT count(*) FROM uploads WHERE state = 'complete' AND flight_id = " + std::to_string(flight)), 1);
  expect_completed_exactly_once(job2);  // the worker process ran it through serve's death

  // The log says what happened, in our words.
  const std::string log = read_whole(dir / "serve.log");
  EXPECT_NE(log.find("the server is not running; starting it again"), std::string::npos) << log;
  EXPECT_EQ(occurrences(log, "running again after"), 2) << log;
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);)
    if (line.find("running again after") != std::string::npos) std::cout << "[ measure ] supervisor: " << line << "\n";
  expect_no_server_text(log, "the service log");
  expect_no_server_text(read_whole(dir / "worker.log"), "the worker log");

  // SIGTERM: a clean exit that stops the (restarted) cluster.
  ::kill(worker, SIGTERM);
  EXPECT_EQ(wait_exit(worker, 60s), 0);
  worker = -1;
  pool.reset();
  ::kill(serve, SIGTERM);
  EXPECT_EQ(wait_exit(serve, 60s), 0);
  serve = -1;
  EXPECT_FALSE(fs::exists(data / "pg" / "postmaster.pid"));
}

TEST_F(PgRestart, ExternalServerStoppedFastAndStartedAgain) {
  db::EmbeddedOptions o;
  o.data_dir = dir / "external";
  o.durable = false;
  o.supervise = false;  // this server is "external": only the test stops and starts it
  external = std::make_unique<db::EmbeddedPostgres>(o);
  const std::string conninfo = external->conninfo();
  ASSERT_NO_FATAL_FAILURE(start_serve({"--db", conninfo, "--data", (dir / "data").string()}));
  ASSERT_NO_FATAL_FAILURE(connect_and_make_flight(conninfo));
  ASSERT_NO_FATAL_FAILURE(start_worker(conninfo));
  const std::int64_t job = start_job(6.0);

  const std::string pg_ctl = (db::EmbeddedPostgres::find_bin_dir() / "pg_ctl").string();
  const std::string pgdata = external->cluster_dir().string();
  ASSERT_EQ(run_pg_tool({pg_ctl, "-D", pgdata, "-m", "fast", "-w", "stop"}, dir / "pg_ctl.log"), 0)
      << read_whole(dir / "pg_ctl.log");
  // Stopped: our 503, whatever the request.
  Client c(port, token);
  for (const Reply& r : {c.get("/v1/campaigns"), c.get("/v1/flights/" + std::to_string(flight) + "/imu"),
                         c.post("/v1/campaigns", {{"name", "x"}, {"imu", {{"model", "m"}, {"serial", "s"}}},
                                                  {"lever_arm_m", {0.0, 0.0, 0.0}}})}) {
    EXPECT_EQ(r.status, 503) << r.body;
    EXPECT_EQ(r.code(), "unavailable") << r.body;
    EXPECT_EQ(r.json()["error"].value("message", ""), "database unavailable; try again shortly");
    expect_no_server_text(r.body, "a 503 body");
  }
  ASSERT_EQ(run_pg_tool({pg_ctl, "-D", pgdata, "-l", (external->cluster_dir() / "server.log").string(), "-w", "start"},
                        dir / "pg_ctl.log"),
            0)
      << read_whole(dir / "pg_ctl.log");
  const double back = wait_recovered(std::chrono::steady_clock::now());
  std::cout << "[ measure ] --db server stopped (fast) and started: requests succeed again " << back
            << " s after it was up\n";
  EXPECT_LT(back, 10.0);  // the pool's reconnect backoff is at most 1 s
  expect_completed_exactly_once(job);
  expect_no_server_text(read_whole(dir / "serve.log"), "the service log");
  expect_no_server_text(read_whole(dir / "worker.log"), "the worker log");
  ::kill(serve, SIGTERM);
  EXPECT_EQ(wait_exit(serve, 60s), 0);
  serve = -1;
}

int main(int argc, char** argv) {
  ::signal(SIGPIPE, SIG_IGN);  // the raw upload client writes to connections the service closed
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
