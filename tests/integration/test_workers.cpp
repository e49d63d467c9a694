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
  ASSERT_TRUE(wait_for([&] { return scalar("SELECT count(*) FROM jobs WHERE state = 'succeeded'") == 10; }, 30s))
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

TEST_F(Workers, KilledWorkersJobCompletesElsewhereWithExactlyOneResultSet) {
  const double lease = 2.0;
  std::int64_t job = enqueue(R"({"test_duration_s": 2.0, "rows": 25})");
  pid_t a = spawn(lease, 0.5);
  ASSERT_TRUE(wait_for([&] {
    return scalar("SELECT count(*) FROM jobs WHERE state = 'running' AND lease_owner LIKE '%:" + std::to_string(a) + "/%'") == 1;
  }, 10s));
  // Mid-job, with progress already written by a heartbeat.
  ASSERT_TRUE(wait_for([&] { return scalar("SELECT (progress > 0)::int FROM jobs WHERE id = " + std::to_string(job)) == 1; }, 5s));
  // The rescuer is already polling when the first worker dies: the time
  // measured is the lease expiry and the rescue, not a process start.
  pid_t b = spawn(lease, 0.5);
  EXPECT_EQ(scalar("SELECT attempt FROM jobs WHERE id = " + std::to_string(job)), 1);
  const int killed = stop(a, SIGKILL);
  EXPECT_TRUE(WIFSIGNALED(killed));
  auto t_kill = std::chrono::steady_clock::now();
  ASSERT_TRUE(wait_for([&] { return scalar("SELECT attempt FROM jobs WHERE id = " + std::to_string(job)) == 2; }, 15s));
  const double lost = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_kill).count();
  ASSERT_TRUE(wait_for([&] { return text("SELECT state FROM jobs WHERE id = " + std::to_string(job)) == "succeeded"; }, 15s));
  std::cout << "[ measure ] SIGKILL'd worker: job re-run " << lost << " s after the kill (lease " << lease << " s)\n";
  EXPECT_LT(lost, lease + 1.5);  // at most one lease (+ rescuer period and polling)
  // Exactly one result set, from attempt 2, by the second worker.
  EXPECT_EQ(scalar("SELECT count(*) FROM result_sets"), 1);
  EXPECT_EQ(scalar("SELECT count(*) FROM gravity_rows"), 25);
  EXPECT_EQ(scalar("SELECT count(*) FROM gravity_rows WHERE job_id = " + std::to_string(job)), 25);
  EXPECT_EQ(scalar("SELECT count(*) FROM closures"), 1);
  auto ex = executions();
  ASSERT_EQ(ex.size(), 2u);
  auto it = ex.begin();
  EXPECT_EQ(it->second, std::make_pair(1, static_cast<int>(a)));
  ++it;
  EXPECT_EQ(it->second, std::make_pair(2, static_cast<int>(b)));
  EXPECT_EQ(scalar("SELECT count(*) FROM job_events WHERE kind = 'rescued' AND job_id = " + std::to_string(job)), 1);
  EXPECT_EQ(scalar("SELECT failures FROM jobs WHERE id = " + std::to_string(job)), 1);
}

TEST_F(Workers, StoppedWorkerHandsItsJobBack) {
  std::int64_t job = enqueue(R"({"test_duration_s": 1.5, "rows": 5})");
  pid_t a = spawn(10, 1);
  ASSERT_TRUE(wait_for([&] { return text("SELECT state FROM jobs WHERE id = " + std::to_string(job)) == "running"; }, 10s));
  auto t0 = std::chrono::steady_clock::now();
  int st = stop(a, SIGTERM);  // grace 0.2 s < the job's remaining time
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 3s);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
  EXPECT_EQ(text("SELECT state FROM jobs WHERE id = " + std::to_string(job)), "queued");
  EXPECT_EQ(scalar("SELECT failures FROM jobs WHERE id = " + std::to_string(job)), 0);
  spawn(10, 1);
  ASSERT_TRUE(wait_for([&] { return text("SELECT state FROM jobs WHERE id = " + std::to_string(job)) == "succeeded"; }, 10s));
  EXPECT_EQ(scalar("SELECT attempt FROM jobs WHERE id = " + std::to_string(job)), 2);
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
// waits for each stage to appear; with a 10-s heartbeat only the stage
// change can have written it within the 5 s it allows.
TEST_F(Workers, StageChangesAreWrittenWhenTheyHappen) {
  namespace fs = std::filesystem;
  db::Pool own(PgEnvironment::conninfo(), 8);  // the pool's 4 + the runner's polls
  server::WorkerOptions o;
  o.workers = 1;
  o.lease_s = 30;
  o.heartbeat_s = 10;
  o.work_root = fs::temp_directory_path() / ("sg-stage-" + std::to_string(::getpid()));
  std::vector<std::string> seen;
  const auto visible_within_5s = [&](std::int64_t job, const std::string& stage) {
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < 5s) {
      auto c = own.acquire();
      if (c->exec("SELECT stage FROM jobs WHERE id = $1", db::Params().int64(job)).text(0, 0) == stage) return true;
      std::this_thread::sleep_for(20ms);
    }
    return false;
  };
  server::WorkerPool workers(own, o, [&](server::JobContext& ctx) -> db::JobResults {
    for (const std::string stage : {"aligning", "filtering", "smoothing"}) {
      ctx.progress(stage, 0.1);
      if (visible_within_5s(ctx.job().fence.job_id, stage)) seen.push_back(stage);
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
  ASSERT_TRUE(wait_for([&] { return text("SELECT state FROM jobs WHERE id = " + std::to_string(job)) == "succeeded"; }, 60s))
      << text("SELECT state FROM jobs WHERE id = " + std::to_string(job));
  workers.stop();
  EXPECT_EQ(seen, (std::vector<std::string>{"aligning", "filtering", "smoothing"}));
  fs::remove_all(o.work_root);
}
