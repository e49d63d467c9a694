// Fault injection by network cut and by killed backends (issue 13, "Prove
// it"), against a real PostgreSQL (the test's own cluster, given a TCP
// listener on the host side of a veth pair, tests/integration/net_namespace.hpp):
// - a worker process in its own network namespace, its link to the
//   database taken down (no RST: packets vanish) for longer than its lease
//   while it runs a job: it gives the job up within its lease without
//   writing a result, a second worker takes the job over once the lease
//   expired and completes it exactly once, and after the link is back the
//   cut-off worker, never restarted, runs a later job;
// - `strapgrav serve` in the namespace, its database link cut mid-upload:
//   the cut request is answered (our 503) or closed within the connection
//   time-outs, and once the link is back the client resumes at the stored
//   offset to a complete file with the SHA-256 of the file sent;
// - the backends of serve's pool and of a worker's pool terminated
//   (pg_terminate_backend) while a job runs and an upload streams: at most
//   the cut request fails, the next one succeeds, the job completes once.
// Without db/connection_options.hpp's TCP time-outs the first two hang for
// the kernel's ~15 minutes of retransmissions. Recovery times are printed.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <fstream>

#include "tests/integration/net_namespace.hpp"
#include "tests/integration/service_faults.hpp"

using namespace strapgrav;
using namespace std::chrono_literals;
using namespace strapgrav::testing;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// Lease and heartbeat period of the workers here: short, so that a cut outlives the lease quickly.
const char* const kLease_s = "6";
const char* const kHeartbeat_s = "1";
constexpr double kLeaseSeconds = 6.0;

/// The fixture: ServiceFaults, a network namespace (when a test asks), the test's cluster.
class NetFaults : public ServiceFaults {
 protected:
  void TearDown() override {
    ServiceFaults::TearDown();  // the processes first: then nothing runs in the namespace
    net.reset();
  }
  /// The namespace and veth pair; skips the test when they cannot be made.
  void make_network() {
    try {
      net = std::make_unique<NetNamespace>();
    } catch (const std::exception& e) {
      GTEST_SKIP() << "network fault injection needs root with CAP_NET_ADMIN and iproute2: " << e.what();
    }
  }
  /**
   * The test's cluster (an "external" server: not supervised); with `tcp`,
   * also listening on the host side of the pair (ALTER SYSTEM, a pg_hba.conf
   * line for the pair's /30, restart), in the test only: the product's
   * embedded cluster has no TCP listener.
   */
  void start_cluster(bool tcp) {
    db::EmbeddedOptions o;
    o.data_dir = dir / "external";
    o.durable = false;
    o.supervise = false;
    external = std::make_unique<db::EmbeddedPostgres>(o);
    unix_conninfo = external->conninfo();
    if (!tcp) return;
    {
      db::Connection c(unix_conninfo);
      c.exec("ALTER SYSTEM SET listen_addresses = '" + net->host_ip() + "'");
    }
    std::ofstream(external->cluster_dir() / "pg_hba.conf", std::ios::app)
        << "host all all " << net->subnet_cidr() << " trust\n";
    const std::string pg_ctl = (db::EmbeddedPostgres::find_bin_dir() / "pg_ctl").string();
    ASSERT_EQ(run_pg_tool({pg_ctl, "-D", external->cluster_dir().string(), "-l",
                           (external->cluster_dir() / "server.log").string(), "-m", "fast", "-w", "restart"},
                          dir / "pg_ctl.log"),
              0)
        << read_whole(dir / "pg_ctl.log");
    // The same server, user and database, by TCP to the host side of the pair.
    tcp_conninfo = "host=" + net->host_ip() + unix_conninfo.substr(unix_conninfo.find(" port="));
    ASSERT_NO_THROW(db::Connection{tcp_conninfo}.exec("SELECT 1")) << "no TCP listener on " << net->host_ip();
  }
  /// Seconds until `cond` holds (polled), or -1 after `limit`.
  static double time_until(const std::function<bool()>& cond, std::chrono::seconds limit) {
    const auto t0 = std::chrono::steady_clock::now();
    return eventually(cond, limit) ? seconds_since(t0) : -1.0;
  }

  std::unique_ptr<NetNamespace> net;
  std::string unix_conninfo, tcp_conninfo;
};

}  // namespace

TEST_F(NetFaults, WorkerCutOffLosesItsLeaseAnotherTakesOverAndItRecoversWithoutRestart) {
  ASSERT_NO_FATAL_FAILURE(make_network());
  if (IsSkipped()) return;
  ASSERT_NO_FATAL_FAILURE(start_cluster(true));
  ASSERT_NO_FATAL_FAILURE(start_serve({"--db", unix_conninfo, "--data", (dir / "data").string()}));
  ASSERT_NO_FATAL_FAILURE(connect_and_make_flight(unix_conninfo));
  const pid_t cutoff = start_worker_named(tcp_conninfo, "cutoff", kLease_s, kHeartbeat_s, net->in_ns({}));
  ASSERT_GT(cutoff, 0);
  const std::int64_t job = start_job(6.0);
  ASSERT_EQ(executions_of(job), (std::vector<std::pair<int, pid_t>>{{1, cutoff}}));
  const std::string id = std::to_string(job);

  // The link goes down; a second worker, on the host, waits for the lease to expire.
  const auto cut_at = std::chrono::steady_clock::now();
  net->cut();
  const pid_t takeover = start_worker_named(unix_conninfo, "takeover", kLease_s, kHeartbeat_s);
  ASSERT_GT(takeover, 0);
  const fs::path cutoff_log = dir / "cutoff.log";
  const bool gave_up = eventually([&] {
    return read_whole(cutoff_log).find("no heartbeat for a whole lease; stopping") != std::string::npos;
  }, 60s);
  const double gave_up_s = seconds_since(cut_at);
  EXPECT_TRUE(gave_up) << "the cut-off worker did not give the job up:\n" << read_whole(cutoff_log);
  const bool taken = eventually([&] {
    return scalar("SELECT (attempt = 2 AND state = 'running')::int FROM jobs WHERE id = " + id) == 1;
  }, 60s);
  const double taken_s = seconds_since(cut_at);
  EXPECT_TRUE(taken) << "no other worker took the job over:\n" << read_whole(dir / "takeover.log");
  std::cout << "[ measure ] link cut: the cut-off worker gave its job up after " << gave_up_s
            << " s, the second worker ran it after " << taken_s << " s (lease " << kLeaseSeconds << " s)\n";
  EXPECT_LT(gave_up_s, kLeaseSeconds + 3.0);  // within its lease, not after the TCP time-outs
  // Down for longer than the lease, whatever the timing above.
  while (seconds_since(cut_at) < kLeaseSeconds + 2.0) std::this_thread::sleep_for(100ms);
  const auto up_at = std::chrono::steady_clock::now();
  net->restore();
  std::cout << "[ measure ] link down for " << seconds_since(cut_at) - seconds_since(up_at) << " s\n";

  // Exactly once: attempt 2 (the second worker) wrote the one result set; attempt 1 ran on the cut-off worker.
  expect_completed_exactly_once(job, 2);
  EXPECT_EQ(executions_of(job), (std::vector<std::pair<int, pid_t>>{{1, cutoff}, {2, takeover}}));
  ASSERT_TRUE(eventually([&] { return read_whole(cutoff_log).find("lease lost; results discarded") != std::string::npos; }, 30s))
      << read_whole(cutoff_log);
  EXPECT_EQ(read_whole(cutoff_log).find("attempt 1: succeeded"), std::string::npos) << read_whole(cutoff_log);

  // Recovery without a restart: with the other worker gone, the cut-off worker's pool reconnects and runs a new job.
  ::kill(takeover, SIGTERM);
  EXPECT_EQ(wait_exit(takeover, 60s), 0);
  others.erase(std::remove(others.begin(), others.end(), takeover), others.end());
  const std::int64_t job2 = start_job(1.0);
  const double ran_s = seconds_since(up_at);
  expect_completed_exactly_once(job2);
  EXPECT_EQ(executions_of(job2), (std::vector<std::pair<int, pid_t>>{{1, cutoff}}));
  std::cout << "[ measure ] link back: the cut-off worker (not restarted) ran a new job " << ran_s
            << " s after the link came up\n";
  expect_no_server_text(read_whole(cutoff_log), "the cut-off worker's log");
  expect_no_server_text(read_whole(dir / "takeover.log"), "the second worker's log");
}

TEST_F(NetFaults, UploadThroughServeWhoseDatabaseLinkIsCutResumesToTheRightSha256) {
  ASSERT_NO_FATAL_FAILURE(make_network());
  if (IsSkipped()) return;
  ASSERT_NO_FATAL_FAILURE(start_cluster(true));
  // serve in the namespace, on the database by TCP; the test's client joins the namespace to reach it.
  ASSERT_NO_FATAL_FAILURE(start_serve({"--db", tcp_conninfo, "--data", (dir / "data").string()}, net->in_ns({})));
  net->run_inside([&] { connect_and_make_flight(unix_conninfo); });
  ASSERT_FALSE(HasFatalFailure());
  const std::string file = imu_file(6u << 20);
  std::chrono::steady_clock::time_point cut_at;
  Reply cut;
  double answered_s = 0;
  net->run_inside([&] {
    cut = upload_with_fault(file, 3u << 20, 2 << 20, [&] {
      cut_at = std::chrono::steady_clock::now();
      net->cut();
    });
    answered_s = seconds_since(cut_at);
  });
  std::cout << "[ measure ] serve's database link cut mid-upload: the upload was answered " << cut.status
            << " (0: connection closed) after " << answered_s << " s\n";
  EXPECT_TRUE(cut.status == 503 || cut.status == 0) << cut.status << " " << cut.body;
  if (cut.status == 503) {
    EXPECT_EQ(cut.code(), "unavailable");
    expect_no_server_text(cut.body, "the cut upload's answer");
  }
  EXPECT_LT(answered_s, 30.0);  // the connection time-outs, not the kernel's retransmissions
  while (seconds_since(cut_at) < 2.0) std::this_thread::sleep_for(100ms);
  const auto up_at = std::chrono::steady_clock::now();
  net->restore();
  double back_s = 0;
  net->run_inside([&] {
    back_s = wait_recovered(up_at);
    complete_upload(file);
  });
  std::cout << "[ measure ] link back: serve answers 200 again after " << back_s << " s\n";
  EXPECT_LT(back_s, 15.0);
  EXPECT_EQ(scalar("SELECT count(*) FROM uploads WHERE state = 'complete' AND flight_id = " + std::to_string(flight)), 1);
  expect_no_server_text(read_whole(dir / "serve.log"), "the service log");
}

TEST_F(NetFaults, BackendsOfServeAndWorkerTerminatedMidJobAndMidUpload) {
  ASSERT_NO_FATAL_FAILURE(start_cluster(false));
  ASSERT_NO_FATAL_FAILURE(start_serve({"--db", unix_conninfo, "--data", (dir / "data").string()}));
  ASSERT_NO_FATAL_FAILURE(connect_and_make_flight(unix_conninfo));
  ASSERT_NO_FATAL_FAILURE(start_worker(unix_conninfo));
  const std::int64_t job = start_job(5.0);
  const std::string file = imu_file(6u << 20);
  std::chrono::steady_clock::time_point killed_at;
  std::int64_t killed = 0;
  const Reply cut = upload_with_fault(file, 3u << 20, 2 << 20, [&] {
    killed_at = std::chrono::steady_clock::now();
    db::Connection admin(unix_conninfo);
    // Every client backend but this one (serve's pool, the worker's, the test's), each waited for (5 s).
    killed = admin.exec("SELECT count(*) FILTER (WHERE pg_terminate_backend(pid, 5000)) FROM pg_stat_activity "
                        "WHERE backend_type = 'client backend' AND pid <> pg_backend_pid()")
                 .int64(0, 0);
  });
  std::cout << "[ measure ] " << killed << " backends terminated mid-job and mid-upload; the upload was answered "
            << cut.status << " (0: connection closed)\n";
  EXPECT_GE(killed, 3);
  EXPECT_TRUE(cut.status == 503 || cut.status == 0 || cut.status == 201) << cut.status << " " << cut.body;
  if (cut.status == 503) {
    EXPECT_EQ(cut.code(), "unavailable");
    expect_no_server_text(cut.body, "the cut upload's answer");
  }
  // The next request succeeds: the pool replaced the dead connections before lending them.
  Client c(port, token);
  const Reply next = c.get("/v1/campaigns");
  EXPECT_EQ(next.status, 200) << next.body;
  std::cout << "[ measure ] the first request after the kill answered " << next.status << " after "
            << seconds_since(killed_at) << " s\n";
  if (cut.status == 201) {  // the kill fell between two chunks: the next one got a new connection
    EXPECT_EQ(cut.json().value("sha256", ""), api::sha256_hex(file));
    expect_stored_upload(file);
  } else {
    ASSERT_NO_FATAL_FAILURE(complete_upload(file));
  }
  expect_completed_exactly_once(job);
  // The worker's pool and its queue listener reconnected: it claims the next job.
  const std::int64_t job2 = start_job(1.0);
  expect_completed_exactly_once(job2);
  expect_no_server_text(read_whole(dir / "serve.log"), "the service log");
  expect_no_server_text(read_whole(dir / "worker.log"), "the worker log");
}

int main(int argc, char** argv) {
  ::signal(SIGPIPE, SIG_IGN);  // the raw upload client writes to connections the service closed
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
