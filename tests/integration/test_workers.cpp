// Worker processes against one PostgreSQL: exactly-once execution across
// processes, a SIGKILL'd worker's job completing elsewhere with exactly one
// result set, and a SIGTERM'd worker handing its job back.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "db/catalog.hpp"
#include "db/job_queue.hpp"
#include "db/pool.hpp"
#include "server/service/worker_pool.hpp"
#include "tests/integration/pg_fixture.hpp"

using namespace strapgrav;
using namespace std::chrono_literals;
using strapgrav::testing::PgEnvironment;

namespace {

class Workers : public ::testing::Test {
 protected:
  void SetUp() override {
    pool = std::make_unique<db::Pool>(PgEnvironment::conninfo(), 4);
    auto c = pool->acquire();
    strapgrav::testing::truncate_all(*c);
    db::Campaign k;
    k.org = "org";
    k.name = "c";
    k.imu_model = "m";
    k.imu_serial = "s";
    db::Flight f;
    f.campaign_id = db::create_campaign(*c, k);
    f.name = "f";
    f.date = "2024-01-01";
    f.reference_json = "[]";
    flight = db::create_flight(*c, f);
    runs = (PgEnvironment::dir() / ("runs-" + std::to_string(::getpid()) + "-" +
                                    ::testing::UnitTest::GetInstance()->current_test_info()->name()))
               .string();
    std::remove(runs.c_str());
  }
  void TearDown() override {
    for (pid_t p : pids) {
      ::kill(p, SIGKILL);
      ::waitpid(p, nullptr, 0);
    }
  }

  /// Starts a worker process and returns once it has said "ready" (its
  /// pool started), so that no test measures process start-up or database
  /// connection time, which a loaded machine stretches without limit.
  pid_t spawn(double lease_s, double heartbeat_s) {
    const std::string out = runs + ".out" + std::to_string(spawned++);
    std::remove(out.c_str());
    pid_t pid = ::fork();
    if (pid == 0) {
      int devnull = ::open("/dev/null", O_WRONLY);
      int log = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(log, 1);
      ::dup2(devnull, 2);
      std::string conn = PgEnvironment::conninfo();
      std::string l = std::to_string(lease_s), h = std::to_string(heartbeat_s);
      ::execl(SG_TEST_WORKER, SG_TEST_WORKER, conn.c_str(), l.c_str(), h.c_str(), runs.c_str(),
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    pids.insert(pid);
    const bool ready = wait_for([&] {
      std::ifstream in(out);
      std::string line;
      return std::getline(in, line) && line == "ready";
    }, std::chrono::seconds(60));
    EXPECT_TRUE(ready) << "worker " << pid << " did not start within 60 s";
    return pid;
  }
  int stop(pid_t pid, int sig) {
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    pids.erase(pid);
    return status;
  }
  std::int64_t enqueue(const std::string& config) {
    db::JobQueue q(*pool);
    db::JobSpec s;
    s.flight_id = flight;
    s.org = "org";
    s.config_json = config;
    return q.enqueue(s);
  }
  std::int64_t scalar(const std::string& sql) {
    auto c = pool->acquire();
    return c->exec(sql).int64(0, 0);
  }
  std::string text(const std::string& sql) {
    auto c = pool->acquire();
    return c->exec(sql).text(0, 0);
  }
  bool wait_for(const std::function<bool()>& cond, std::chrono::milliseconds limit) {
    auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < limit) {
      if (cond()) return true;
      std::this_thread::sleep_for(20ms);
    }
    return cond();
  }
  /// job id -> (attempt, pid) of each execution, from the runs file.
  std::multimap<std::int64_t, std::pair<int, int>> executions() {
    std::multimap<std::int64_t, std::pair<int, int>> out;
    std::ifstream in(runs);
    std::int64_t job;
    int attempt, pid;
    while (in >> job >> attempt >> pid) out.emplace(job, std::make_pair(attempt, pid));
    return out;
  }

  std::unique_ptr<db::Pool> pool;
  std::int64_t flight = 0;
  std::string runs;
  std::set<pid_t> pids;
  int spawned = 0;
};

}  // namespace

TEST_F(Workers, TwoWorkerProcessesRunTenJobsEachExactlyOnce) {
  // Both workers polling before the jobs arrive, so that both take some.
  pid_t a = spawn(5, 1), b = spawn(5, 1);
  for (int i = 0; i < 10; ++i) enqueue(R"({"test_duration_s": 0.3, "rows": 10})");
  ASSERT_TRUE(wait_for([&] { return scalar("SELECT count(*) FROM jobs WHERE state = 'succeeded'") == 10; }, 60s))
      << scalar("SELECT count(*) FROM jobs WHERE state = 'succeeded'");
  auto ex = executions();
  EXPECT_EQ(ex.size(), 10u);
  std::set<std::int64_t> jobs;
  std::set<int> workers;
  for (auto& [job, run] : ex) {
    jobs.insert(job);
    workers.insert(run.second);
    EXPECT_EQ(run.first, 1);
  }
  EXPECT_EQ(jobs.size(), 10u);
  EXPECT_EQ(workers.size(), 2u);  // both processes took jobs
  EXPECT_EQ(scalar("SELECT count(*) FROM result_sets"), 10);
  EXPECT_EQ(scalar("SELECT count(*) FROM gravity_rows"), 100);
  EXPECT_EQ(scalar("SELECT max(attempt) FROM jobs"), 1);
  // SIGTERM: clean exit.
  int sa = stop(a, SIGTERM), sb = stop(b, SIGTERM);
  EXPECT_TRUE(WIFEXITED(sa) && WEXITSTATUS(sa) == 0);
  EXPECT_TRUE(WIFEXITED(sb) && WEXITSTATUS(sb) == 0);
}

// The re-run's delay is measured from the database's timestamps (the dead
// attempt's last lease expiry, the rescue, the second claim), not from the
// test's clock: a loaded machine stretches the test's steps, not those. The
// job is long (30 s: it cannot end before the kill however slow the test
// is) and is shortened in the database once its first worker is dead.
TEST_F(Workers, KilledWorkersJobCompletesElsewhereWithExactlyOneResultSet) {
  const double lease = 2.0;
  std::int64_t job = enqueue(R"({"test_duration_s": 30, "rows": 25})");
  const std::string id = std::to_string(job);
  pid_t a = spawn(lease, 0.5);
  ASSERT_TRUE(wait_for([&] {
    return scalar("SELECT count(*) FROM jobs WHERE state = 'running' AND lease_owner LIKE '%:" + std::to_string(a) + "/%'") == 1;
  }, 60s));
  // Mid-job, with progress already written by a heartbeat.
  ASSERT_TRUE(wait_for([&] { return scalar("SELECT (progress > 0)::int FROM jobs WHERE id = " + id) == 1; }, 60s));
  // The rescuer is already running when the first worker dies, but frozen
  // (SIGSTOP) while the test reads the dead attempt's last lease expiry, so
  // that the rescue cannot come before that read; it resumes at once after.
  pid_t b = spawn(lease, 0.5);
  ::kill(b, SIGSTOP);
  const int killed = stop(a, SIGKILL);
  EXPECT_TRUE(WIFSIGNALED(killed));
  ASSERT_EQ(scalar("SELECT attempt FROM jobs WHERE id = " + id), 1);
  const std::string lease_end = text("SELECT to_char(lease_expires, 'YYYY-MM-DD HH24:MI:SS.US TZH') FROM jobs WHERE id = " + id);
  {
    auto c = pool->acquire();
    c->exec("UPDATE jobs SET config = jsonb_set(config, '{test_duration_s}', '1.0') WHERE id = " + id);
  }
  ::kill(b, SIGCONT);
  ASSERT_TRUE(wait_for([&] { return text("SELECT state FROM jobs WHERE id = " + id) == "succeeded"; }, 60s));
  const auto seconds = [&](const std::string& sql) {
    auto c = pool->acquire();
    return c->exec(sql).real(0, 0);
  };
  // Rescued no earlier than the dead lease ran out; claimed again after the rescue.
  const double rescued_after_s = seconds(
      "SELECT extract(epoch FROM (SELECT at FROM job_events WHERE kind = 'rescued' AND job_id = " + id +
      ") - '" + lease_end + "'::timestamptz)::float8");
  const double reclaimed_after_s = seconds(
      "SELECT extract(epoch FROM (SELECT at FROM job_events WHERE kind = 'claimed' AND attempt = 2 AND job_id = " + id +
      ") - '" + lease_end + "'::timestamptz)::float8");
  std::cout << "[ measure ] SIGKILL'd worker: rescued " << rescued_after_s << " s and claimed again "
            << reclaimed_after_s << " s after its lease ran out (lease " << lease << " s, rescuer 0.2 s)\n";
  EXPECT_GE(rescued_after_s, 0.0);
  EXPECT_GE(reclaimed_after_s, rescued_after_s);
  EXPECT_LT(reclaimed_after_s, 10 * lease);  // the rescuer polls every 0.2 s: a bound with room, not a race
  // Exactly one result set, from attempt 2, by the second worker.
  EXPECT_EQ(scalar("SELECT attempt FROM jobs WHERE id = " + id), 2);
  EXPECT_EQ(scalar("SELECT count(*) FROM result_sets"), 1);
  EXPECT_EQ(scalar("SELECT count(*) FROM gravity_rows"), 25);
  EXPECT_EQ(scalar("SELECT count(*) FROM gravity_rows WHERE job_id = " + id), 25);
  EXPECT_EQ(scalar("SELECT count(*) FROM closures"), 1);
  auto ex = executions();
  ASSERT_EQ(ex.size(), 2u);
  auto it = ex.begin();
  EXPECT_EQ(it->second, std::make_pair(1, static_cast<int>(a)));
  ++it;
  EXPECT_EQ(it->second, std::make_pair(2, static_cast<int>(b)));
  EXPECT_EQ(scalar("SELECT count(*) FROM job_events WHERE kind = 'rescued' AND job_id = " + id), 1);
  EXPECT_EQ(scalar("SELECT failures FROM jobs WHERE id = " + id), 1);
}

// SIGTERM while the job runs: the job is long (60 s) so that the 0.2-s grace
// can never let it finish; the stop is bounded well below the job's length
// (it did not wait for the job). The handed-back job is then shortened in
// the database so that the second worker's run is quick.
TEST_F(Workers, StoppedWorkerHandsItsJobBack) {
  std::int64_t job = enqueue(R"({"test_duration_s": 60, "rows": 5})");
  const std::string id = std::to_string(job);
  pid_t a = spawn(10, 1);
  ASSERT_TRUE(wait_for([&] { return text("SELECT state FROM jobs WHERE id = " + id) == "running"; }, 60s));
  auto t0 = std::chrono::steady_clock::now();
  int st = stop(a, SIGTERM);
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "[ measure ] SIGTERM'd worker exited " << took_s << " s after the signal (grace 0.2 s)\n";
  EXPECT_LT(took_s, 30.0);  // the job had ≥ 30 s left: it was stopped, not waited for
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
  EXPECT_EQ(text("SELECT state FROM jobs WHERE id = " + id), "queued");
  EXPECT_EQ(scalar("SELECT failures FROM jobs WHERE id = " + id), 0);
  EXPECT_EQ(scalar("SELECT count(*) FROM job_events WHERE kind = 'released' AND job_id = " + id), 1);
  {
    auto c = pool->acquire();
    c->exec("UPDATE jobs SET config = jsonb_set(config, '{test_duration_s}', '0.2') WHERE id = " + id);
  }
  spawn(10, 1);
  ASSERT_TRUE(wait_for([&] { return text("SELECT state FROM jobs WHERE id = " + id) == "succeeded"; }, 60s));
  EXPECT_EQ(scalar("SELECT attempt FROM jobs WHERE id = " + id), 2);
  EXPECT_EQ(scalar("SELECT count(*) FROM result_sets"), 1);
}

STRAPGRAV_PG_TEST_MAIN()

// A killed worker's job directory (its copy of the IMU file) is removed when
// a pool starts on the same root; live workers' directories and other files stay.
TEST(WorkDirectories, StaleJobDirectoriesOfDeadProcessesAreRemoved) {
  namespace fs = std::filesystem;
  const fs::path root = fs::temp_directory_path() / ("sg-work-" + std::to_string(::getpid()));
  fs::remove_all(root);
  // A process that has exited: its pid names no process once it is reaped.
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  const fs::path stale = root / ("7-1-" + std::to_string(dead));
  const fs::path live = root / ("8-2-" + std::to_string(::getpid()));
  const fs::path other = root / "notes";
  for (const fs::path& d : {stale, live, other}) fs::create_directories(d);
  std::ofstream(stale / "imu.csv") << "time_s\n";
  const std::vector<fs::path> removed = strapgrav::server::remove_stale_work_directories(root);
  ASSERT_EQ(removed.size(), 1u);
  EXPECT_EQ(removed.front(), stale);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
  fs::remove_all(root);
}

// A new stage is in the database at once, not at the next heartbeat (issue
// 13: the 10-s heartbeat hid the stages of short jobs). The runner itself
// waits for each stage to appear; with a 10-min heartbeat only the stage
// change can have written it within the 60 s it allows.
TEST_F(Workers, StageChangesAreWrittenWhenTheyHappen) {
  namespace fs = std::filesystem;
  db::Pool own(PgEnvironment::conninfo(), 8);  // the pool's 4 + the runner's polls
  server::WorkerOptions o;
  o.workers = 1;
  o.lease_s = 1800;
  o.heartbeat_s = 600;
  o.work_root = fs::temp_directory_path() / ("sg-stage-" + std::to_string(::getpid()));
  std::vector<std::string> seen;
  const auto visible_within_60s = [&](std::int64_t job, const std::string& stage) {
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < 60s) {
      auto c = own.acquire();
      if (c->exec("SELECT stage FROM jobs WHERE id = $1", db::Params().int64(job)).text(0, 0) == stage) return true;
      std::this_thread::sleep_for(20ms);
    }
    return false;
  };
  server::WorkerPool workers(own, o, [&](server::JobContext& ctx) -> db::JobResults {
    for (const std::string stage : {"aligning", "filtering", "smoothing"}) {
      ctx.progress(stage, 0.1);
      if (visible_within_60s(ctx.job().fence.job_id, stage)) seen.push_back(stage);
      ctx.progress(stage, 0.5);  // the same stage again: no extra write needed
    }
    db::JobResults r;
    r.gravity_csv = ctx.work_dir() / "gravity.csv";
    std::ofstream(r.gravity_csv) << "time_s,lat_deg,lon_deg,h_m,line,dgn_mgal,dge_mgal,dgd_mgal,sdgn_mgal,sdge_mgal,sdgd_mgal\n"
                                 << "1,50,10,1000,L1,0,0,1,1,1,1\n";
    r.report = "stages";
    return r;
  });
  workers.start();
  const std::int64_t job = enqueue("{}");
  ASSERT_TRUE(wait_for([&] { return text("SELECT state FROM jobs WHERE id = " + std::to_string(job)) == "succeeded"; }, 240s))
      << text("SELECT state FROM jobs WHERE id = " + std::to_string(job));
  workers.stop();
  EXPECT_EQ(seen, (std::vector<std::string>{"aligning", "filtering", "smoothing"}));
  fs::remove_all(o.work_root);
}

// A job that outlives its lease several times over on a live worker (issue
// 13, defect 10): lease 1 s, heartbeat 0.25 s, a 5-s job. It completes once,
// on attempt 1, never re-queued by the rescuer (which runs in the same
// process every 0.2 s), and its lease end moved forward again and again.
TEST_F(Workers, JobRunsSeveralLeasesOnALiveWorker) {
  const double lease_s = 1.0, job_s = 5.0;
  std::int64_t job = enqueue(R"({"test_duration_s": 5.0, "rows": 7})");
  const std::string id = std::to_string(job);
  spawn(lease_s, 0.25);
  std::set<std::string> lease_ends;  // the distinct lease_expires seen while it ran
  ASSERT_TRUE(wait_for([&] {
    auto c = pool->acquire();
    db::Result r = c->exec("SELECT state, coalesce(to_char(lease_expires, 'HH24:MI:SS.US'), '') FROM jobs WHERE id = " + id);
    if (r.text(0, 0) == "running" && !r.text(0, 1).empty()) lease_ends.insert(r.text(0, 1));
    return r.text(0, 0) == "succeeded" || r.text(0, 0) == "failed";
  }, 120s));
  EXPECT_EQ(text("SELECT state FROM jobs WHERE id = " + id), "succeeded");
  EXPECT_EQ(scalar("SELECT attempt FROM jobs WHERE id = " + id), 1);
  EXPECT_EQ(scalar("SELECT failures FROM jobs WHERE id = " + id), 0);
  EXPECT_EQ(scalar("SELECT count(*) FROM job_events WHERE kind IN ('rescued', 'retry', 'released') AND job_id = " + id), 0);
  EXPECT_EQ(scalar("SELECT count(*) FROM job_events WHERE kind = 'claimed' AND job_id = " + id), 1);
  EXPECT_EQ(executions().size(), 1u);
  EXPECT_EQ(scalar("SELECT count(*) FROM gravity_rows WHERE job_id = " + id), 7);
  // Ran for several leases (database clock, claim to success) and was renewed each time.
  auto c = pool->acquire();
  const double ran_s = c->exec("SELECT extract(epoch FROM (SELECT at FROM job_events WHERE kind = 'succeeded' AND job_id = " +
                               id + ") - (SELECT at FROM job_events WHERE kind = 'claimed' AND job_id = " + id + "))::float8")
                           .real(0, 0);
  std::cout << "[ measure ] a " << job_s << "-s job ran " << ran_s << " s on a " << lease_s << "-s lease; "
            << lease_ends.size() << " distinct lease ends seen\n";
  EXPECT_GE(ran_s, 4 * lease_s);
  EXPECT_GE(lease_ends.size(), 3u);
}

// The heartbeat keeps failing (a database error on every renewal, the
// process and its connections alive) for longer than a lease: the keeper
// tells the runner to stop (server/service/detail/lease_keeper.cpp, "no
// heartbeat for a whole lease"), the attempt writes nothing, and the
// rescuer's re-run completes the job exactly once. The failures come from a
// statement-level trigger that refuses every UPDATE of jobs while the test
// says so: a row trigger would not fire once the lease has run out (the
// fence then matches no row and the heartbeat answers LeaseLost, the other
// branch), and the rescuer is held off too, until the test lifts the
// refusal after the runner stopped.
TEST_F(Workers, HeartbeatFailingForAWholeLeaseStopsTheRunner) {
  namespace fs = std::filesystem;
  const auto refuse_updates = [&](bool on) {
    auto c = pool->acquire();
    c->exec(on ? "INSERT INTO test_refuse_job_updates VALUES (true)" : "TRUNCATE test_refuse_job_updates");
  };
  {
    auto c = pool->acquire();
    c->exec("CREATE TABLE IF NOT EXISTS test_refuse_job_updates (on_ boolean)");
    c->exec("TRUNCATE test_refuse_job_updates");
    c->exec(R"SQL(
      CREATE OR REPLACE FUNCTION test_refuse_job_updates() RETURNS trigger LANGUAGE plpgsql AS $$
      BEGIN
        IF EXISTS (SELECT 1 FROM test_refuse_job_updates) THEN
          RAISE EXCEPTION 'test: updates of jobs refused';
        END IF;
        RETURN NULL;
      END $$)SQL");
    c->exec("DROP TRIGGER IF EXISTS test_refuse_job_updates ON jobs");
    c->exec("CREATE TRIGGER test_refuse_job_updates BEFORE UPDATE ON jobs FOR EACH STATEMENT"
            " EXECUTE FUNCTION test_refuse_job_updates()");
  }
  const std::int64_t job = enqueue("{}");
  const std::string id = std::to_string(job);
  db::Pool own(PgEnvironment::conninfo(), 8);
  server::WorkerOptions o;
  o.workers = 1;
  o.lease_s = 1.0;
  o.heartbeat_s = 0.25;
  o.poll_s = 0.2;
  o.rescue_s = 0.2;
  o.backoff_base_s = 0.05;
  o.backoff_cap_s = 0.1;
  o.work_root = fs::temp_directory_path() / ("sg-hbfail-" + std::to_string(::getpid()));
  std::mutex m;
  std::map<int, server::StopReason> stopped;  // attempt -> why its runner stopped
  std::map<int, double> ran_s;                // attempt -> how long its runner ran
  server::WorkerPool workers(own, o, [&](server::JobContext& ctx) -> db::JobResults {
    const int attempt = ctx.job().fence.attempt;
    const auto t0 = std::chrono::steady_clock::now();
    // Attempt 1 runs until told to stop (or 120 s, which fails the test); attempt 2 at once.
    while (attempt == 1 && !ctx.stop_requested() && std::chrono::steady_clock::now() - t0 < 120s)
      std::this_thread::sleep_for(10ms);
    {
      std::lock_guard lk(m);
      stopped[attempt] = ctx.stop_reason();
      ran_s[attempt] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    db::JobResults r;
    r.gravity_csv = ctx.work_dir() / "gravity.csv";
    std::ofstream(r.gravity_csv) << "time_s,lat_deg,lon_deg,h_m,line,dgn_mgal,dge_mgal,dgd_mgal,sdgn_mgal,sdge_mgal,sdgd_mgal\n"
                                 << "1,50,10,1000,L1,0,0," << attempt << ",1,1,1\n";
    r.report = "attempt " + std::to_string(attempt);
    return r;  // attempt 1 returns results too: the pool must discard them
  });
  workers.start();
  // Attempt 1 is running (claimed, its stage written): from now on every renewal fails.
  const bool running = wait_for([&] { return text("SELECT state FROM jobs WHERE id = " + id) == "running"; }, 120s);
  EXPECT_TRUE(running);
  refuse_updates(true);
  const bool told = running && wait_for([&] {
    std::lock_guard lk(m);
    return stopped.count(1) == 1;
  }, 240s);
  EXPECT_EQ(scalar("SELECT count(*) FROM job_events WHERE kind = 'rescued' AND job_id = " + id), 0);
  refuse_updates(false);  // the rescuer may take the job back now
  const bool done = told && wait_for([&] { return text("SELECT state FROM jobs WHERE id = " + id) == "succeeded"; }, 240s);
  workers.stop();
  {
    auto c = pool->acquire();
    c->exec("DROP TRIGGER IF EXISTS test_refuse_job_updates ON jobs");
  }
  fs::remove_all(o.work_root);
  ASSERT_TRUE(done) << text("SELECT state FROM jobs WHERE id = " + id);
  std::lock_guard lk(m);
  ASSERT_EQ(stopped.count(1), 1u);
  EXPECT_EQ(stopped[1], server::StopReason::LeaseLost);
  EXPECT_LT(ran_s[1], 120.0);  // stopped, not run out
  EXPECT_GT(ran_s[1], 0.9 * o.lease_s);  // not before a whole lease without a renewal (the runner starts just after the keeper)
  EXPECT_EQ(stopped[2], server::StopReason::None);
  std::cout << "[ measure ] heartbeats refused: attempt 1 told to stop after " << ran_s[1] << " s (lease "
            << o.lease_s << " s)\n";
  // Attempt 1 wrote nothing; attempt 2's result is the only one.
  EXPECT_EQ(scalar("SELECT attempt FROM jobs WHERE id = " + id), 2);
  EXPECT_EQ(scalar("SELECT count(*) FROM result_sets WHERE job_id = " + id), 1);
  EXPECT_EQ(scalar("SELECT count(*) FROM gravity_rows WHERE job_id = " + id), 1);
  EXPECT_EQ(scalar("SELECT dgd_mgal::int FROM gravity_rows WHERE job_id = " + id), 2);
  EXPECT_EQ(text("SELECT report FROM result_sets WHERE job_id = " + id), "attempt 2");
  EXPECT_EQ(scalar("SELECT count(*) FROM job_events WHERE kind = 'succeeded' AND job_id = " + id), 1);
  EXPECT_EQ(scalar("SELECT count(*) FROM job_events WHERE kind = 'succeeded' AND attempt = 1 AND job_id = " + id), 0);
  EXPECT_EQ(scalar("SELECT count(*) FROM job_events WHERE kind = 'rescued' AND attempt = 1 AND job_id = " + id), 1);
}
