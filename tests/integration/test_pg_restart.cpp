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

#include "tests/integration/service_faults.hpp"

using namespace strapgrav;
using namespace std::chrono_literals;
using namespace strapgrav::testing;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// The fixture of these tests (tests/integration/service_faults.hpp).
class PgRestart : public ServiceFaults {};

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
