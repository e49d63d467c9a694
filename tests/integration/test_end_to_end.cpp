// End to end through HTTP (CTest label "long"): simulate a 1.2-hour 300 Hz
// survey flight, create campaign and flight, upload its files, queue a job,
// poll progress to completion, download the product — identical to
// `strapgrav process` on the same files. The worker pool uses the product
// runner (server/service/process_runner), which runs `strapgrav process`.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cerrno>
#include <functional>
#include <fstream>
#include <map>
#include <iostream>
#include <sstream>
#include <thread>

#include "api/crypto.hpp"
#include "api/service.hpp"
#include "db/pool.hpp"
#include "server/service/http_server.hpp"
#include "server/service/service_log.hpp"
#include "server/service/process_runner.hpp"
#include "server/service/worker_pool.hpp"
#include "tests/integration/child_process.hpp"
#include "tests/integration/http_client.hpp"
#include "tests/integration/pg_fixture.hpp"

using namespace strapgrav;
using namespace std::chrono_literals;
using nlohmann::json;
using strapgrav::testing::Client;
using strapgrav::testing::PgEnvironment;
namespace fs = std::filesystem;
using strapgrav::testing::read_whole;
using strapgrav::testing::run_to_exit;

namespace {


/// CSV as rows of fields; numbers compared as doubles (the text format may differ).
std::vector<std::vector<std::string>> rows_of(const std::string& csv) {
  std::vector<std::vector<std::string>> out;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) f.push_back(cell);
    if (!line.empty() && line.back() == ',') f.emplace_back();
    out.push_back(f);
  }
  return out;
}

}  // namespace

TEST(EndToEnd, UploadQueuePollDownloadMatchesProcess) {
  server::set_log_quiet(true);
  const fs::path dir = PgEnvironment::dir() / "e2e";
  fs::create_directories(dir);
  const std::string exe = STRAPGRAV_EXE;
  ASSERT_EQ(run_to_exit({exe, "simulate", "--scenario", std::string(STRAPGRAV_SOURCE_DIR) + "/tests/data/short_survey.json",
                 "--out", (dir / "sim").string(), "--quiet"}),
            0);
  ASSERT_EQ(run_to_exit({exe, "process", "--imu", (dir / "sim" / "imu.csv").string(), "--gnss",
                 (dir / "sim" / "gnss.csv").string(), "--config", (dir / "sim" / "config.json").string(),
                 "--out", (dir / "reference").string(), "--quiet"}),
            0);

  db::Pool pool(PgEnvironment::conninfo(), 16);
  std::string token;
  {
    auto c = pool.acquire();
    strapgrav::testing::truncate_all(*c);
    token = api::create_token(*c, api::Role::Crew, "survey", "e2e");
  }
  api::ServiceOptions so;
  so.job_status_cache_s = 0.05;  // the poller sees each heartbeat's progress
  api::Service service(pool, so);
  server::HttpOptions h;
  h.port = 0;
  server::HttpServer http(service, h);
  http.start();
  server::WorkerOptions w;
  w.workers = 1;
  w.lease_s = 30;
  w.heartbeat_s = 0.1;  // progress reaches the poller ten times a second (the job runs ~2 s)
  w.poll_s = 0.2;
  server::ProcessRunnerOptions ro;
  ro.executable = exe;
  server::WorkerPool workers(pool, w, server::make_process_runner(ro));
  workers.start();

  Client c(http.port(), token);
  auto k = c.post("/v1/campaigns", {{"name", "short survey"}, {"imu", {{"model", "sim"}, {"serial", "SIM-1"}}},
                                    {"lever_arm_m", {0.0, 0.0, -1.5}}});
  ASSERT_EQ(k.status, 201) << k.body;
  auto f = c.post("/v1/campaigns/" + std::to_string(k.json()["id"].get<std::int64_t>()) + "/flights",
                  {{"name", "day 1"}, {"date", "2013-03-15"},
                   {"reference", {{{"lat_deg", 50.0}, {"lon_deg", 10.0}, {"h_m", 301.5}, {"dg_mgal", 67.26537142151727}}}}});
  ASSERT_EQ(f.status, 201) << f.body;
  const std::string flight = "/v1/flights/" + std::to_string(f.json()["id"].get<std::int64_t>());

  for (const char* kind : {"imu", "gnss"}) {
    const std::string data = read_whole(dir / "sim" / (std::string(kind) + ".csv"));
    auto t0 = std::chrono::steady_clock::now();
    auto r = c.send("PUT", flight + "/" + kind, data);
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(r.status, 201) << r.body;
    EXPECT_EQ(r.json()["sha256"], api::sha256_hex(data));
    std::cout << "[ measure ] upload " << kind << ".csv " << static_cast<double>(data.size()) / 1e6 << " MB in " << s << " s = "
              << static_cast<double>(data.size()) / 1e6 / s << " MB/s\n";
  }
  const json config = json::parse(read_whole(dir / "sim" / "config.json"));
  auto q = c.post(flight + "/jobs", {{"config", config}});
  ASSERT_EQ(q.status, 202) << q.body;
  const std::string job = "/v1/jobs/" + std::to_string(q.json()["job_id"].get<std::int64_t>());
  json st;
  std::set<std::string> stages;
  std::set<double> processing_fractions;  // what a poller sees while the engine runs
  double last_progress = 0;
  int backwards = 0;
  std::vector<std::string> polled;  // "stage progress" of every running poll, for the message
  auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < 300s) {
    st = c.get(job).json();
    stages.insert(st["stage"].get<std::string>());
    // "processing", or "processing: STAGE" when the engine names its stage.
    if (st["state"] == "running" && st["stage"].get<std::string>().rfind("processing", 0) == 0)
      processing_fractions.insert(st["progress"].get<double>());
    if (st["state"] == "running") {
      backwards += st["progress"].get<double>() < last_progress;
      last_progress = st["progress"].get<double>();
      polled.push_back(st["stage"].get<std::string>() + " " + std::to_string(last_progress));
    }
    if (st["state"] == "succeeded" || st["state"] == "failed") break;
    std::this_thread::sleep_for(40ms);
  }
  ASSERT_EQ(st["state"], "succeeded") << st.dump();
  std::cout << "[ measure ] job: queued to succeeded in "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s\n";
  EXPECT_FALSE(processing_fractions.empty()) << "progress stages seen: " << json(stages).dump();
  // Fine-grained progress: the engine's fraction reaches the poller with the
  // heartbeat (0.1 s here), so several distinct values strictly inside the
  // processing span 0.05…0.95 are seen, never going backwards.
  std::size_t intermediate = 0;
  for (double p : processing_fractions) intermediate += p > 0.05 && p < 0.95;
  std::cout << "[ measure ] " << intermediate << " distinct progress fractions inside 0.05-0.95\n";
  EXPECT_GE(intermediate, 3u) << "processing fractions seen: " << json(processing_fractions).dump();
  EXPECT_EQ(backwards, 0) << json(polled).dump();

  // The product equals `strapgrav process` on the same files, value for value.
  auto csv = c.get(flight + "/gravity?format=csv");
  ASSERT_EQ(csv.status, 200);
  auto got = rows_of(csv.body);
  auto want = rows_of(read_whole(dir / "reference" / "gravity.csv"));
  ASSERT_EQ(got.size(), want.size());
  ASSERT_GT(got.size(), 1000u);
  EXPECT_EQ(got[0], std::vector<std::string>(want[0].begin(), want[0].begin() + 11));
  std::size_t differing = 0;
  for (std::size_t i = 1; i < got.size(); ++i)
    for (std::size_t j = 0; j < 11; ++j) {
      const std::string& a = got[i][j];
      const std::string& b = j < want[i].size() ? want[i][j] : std::string();
      bool same = j == 4 ? a == b
                         : (a.empty() && (b.empty() || b == "nan")) ||
                               (!a.empty() && !b.empty() && std::stod(a) == std::stod(b));
      if (!same && differing++ < 5) ADD_FAILURE() << "row " << i << " column " << got[0][j] << ": " << a << " vs " << b;
    }
  EXPECT_EQ(differing, 0u);
  EXPECT_EQ(json::parse(c.get(flight + "/closure").body), json::parse(read_whole(dir / "reference" / "closure.json")));
  EXPECT_EQ(json::parse(c.get(flight + "/lines").body), json::parse(read_whole(dir / "reference" / "lines.json")));
  auto table = c.get("/v1/campaigns/" + std::to_string(k.json()["id"].get<std::int64_t>()) + "/closures").json();
  ASSERT_EQ(table["closures"].size(), 1u);
  EXPECT_EQ(table["closures"][0]["day_of_year"], 74);
  EXPECT_DOUBLE_EQ(table["closures"][0]["closure_mgal"].get<double>(),
                   json::parse(read_whole(dir / "reference" / "closure.json"))["closure_mgal"].get<double>());

  // Polls for up to 60 s (a loaded 2-core CI stretches every step).
  const auto eventually = [](const std::function<bool()>& cond) {
    for (auto since = std::chrono::steady_clock::now(); std::chrono::steady_clock::now() - since < 60s;) {
      if (cond()) return true;
      std::this_thread::sleep_for(20ms);
    }
    return cond();
  };

  // A config the engine refuses: failed with its message, not retried.
  json bad = config;
  bad["no_such_key"] = 1;
  auto q3 = c.post(flight + "/jobs", {{"config", bad}});
  ASSERT_EQ(q3.status, 202);
  const std::string job3 = "/v1/jobs/" + std::to_string(q3.json()["job_id"].get<std::int64_t>());
  json s3;
  eventually([&] {
    s3 = c.get(job3).json();
    return s3["state"] == "failed" || s3["state"] == "succeeded";
  });
  EXPECT_EQ(s3["state"], "failed") << s3.dump();
  EXPECT_NE(s3["error"].get<std::string>().find("no_such_key"), std::string::npos) << s3.dump();
  EXPECT_EQ(s3["attempt"], 1);
  workers.stop();

  // The progress protocol (STRAPGRAV_PROGRESS_FD) with named stages, from a
  // stand-in for `strapgrav process` that reports "progress F STAGE" lines.
  // It goes on from each step only when the test has seen it (the file
  // DIR/go-F), not after a fixed 0.6 s a loaded poller may miss.
  const fs::path fake = dir / "fake-process.sh";
  std::ofstream(fake) << "#!/bin/sh\n"
                         "while [ $# -gt 0 ]; do [ \"$1\" = --out ] && out=\"$2\"; shift; done\n"
                         "for f in 0.25 0.5 0.75; do echo \"progress $f filter\" >&3;"
                         " while [ ! -e \"" << dir.string() << "/go-$f\" ]; do sleep 0.02; done; done\n"
                         "mkdir -p \"$out\"\n"
                         "printf 'time_s,lat_deg,lon_deg,h_m,line,dgn_mgal,dge_mgal,dgd_mgal,sdgn_mgal,sdge_mgal,sdgd_mgal\\n"
                         "1,50,10,300,L1,0,0,1.5,1,1,0.5\\n' > \"$out/gravity.csv\"\n";
  fs::permissions(fake, fs::perms::owner_all);
  server::ProcessRunnerOptions fo;
  fo.executable = fake;
  server::WorkerPool fake_workers(pool, w, server::make_process_runner(fo));
  fake_workers.start();
  auto q4 = c.post(flight + "/jobs", {{"config", config}});
  ASSERT_EQ(q4.status, 202);
  const std::string job4 = "/v1/jobs/" + std::to_string(q4.json()["job_id"].get<std::int64_t>());
  json s4;
  for (const char* reported : {"0.25", "0.5", "0.75"}) {
    const double p = 0.05 + 0.9 * std::stod(reported);
    EXPECT_TRUE(eventually([&] {
      s4 = c.get(job4).json();
      return s4["state"] == "running" && std::abs(s4["progress"].get<double>() - p) < 1e-9;
    })) << "progress " << p << " not seen: " << s4.dump();
    EXPECT_EQ(s4["stage"], "processing: filter");
    std::ofstream(dir / (std::string("go-") + reported));
  }
  eventually([&] {
    s4 = c.get(job4).json();
    return s4["state"] == "succeeded" || s4["state"] == "failed";
  });
  EXPECT_EQ(s4["state"], "succeeded") << s4.dump();
  EXPECT_EQ(c.get(flight + "/gravity?format=csv").body.substr(0, 6), "time_s");
  fake_workers.stop();

  // Cancel while the child runs: a stand-in that runs until it is killed
  // (a ~2-s `strapgrav process` could end before a cancel from a loaded
  // test arrives). Its process group is killed, the job is cancelled and
  // stores nothing. The latency is read from the database's timestamps.
  const fs::path slow = dir / "slow-process.sh";
  const fs::path slow_pid = dir / "slow-process.pid";
  std::ofstream(slow) << "#!/bin/sh\necho $$ > " << slow_pid.string()
                      << "\necho \"progress 0.1 integrating\" >&3\nsleep 600\n";
  fs::permissions(slow, fs::perms::owner_all);
  server::ProcessRunnerOptions slow_options;
  slow_options.executable = slow;
  server::WorkerPool slow_workers(pool, w, server::make_process_runner(slow_options));
  slow_workers.start();
  auto q2 = c.post(flight + "/jobs", {{"config", config}});
  ASSERT_EQ(q2.status, 202);
  const std::int64_t jid2 = q2.json()["job_id"].get<std::int64_t>();
  const std::string job2 = "/v1/jobs/" + std::to_string(jid2);
  ASSERT_TRUE(eventually([&] { return c.get(job2).json()["stage"] == "processing: integrating"; })) << c.get(job2).body;
  pid_t child = 0;
  ASSERT_TRUE(std::ifstream(slow_pid) >> child);
  ASSERT_EQ(c.send("POST", job2 + "/cancel").status, 202);
  json s2;
  EXPECT_TRUE(eventually([&] { return (s2 = c.get(job2).json())["state"] != "running"; }));
  EXPECT_EQ(s2["state"], "cancelled") << s2.dump();
  double took = 0;
  {
    auto conn = pool.acquire();
    took = conn->exec("SELECT extract(epoch FROM (SELECT finished_at FROM jobs WHERE id = $1)"
                      " - (SELECT at FROM job_events WHERE kind = 'cancel' AND job_id = $1))::float8",
                      db::Params().int64(jid2))
               .real(0, 0);
    EXPECT_EQ(conn->exec("SELECT count(*) FROM result_sets WHERE job_id = $1", db::Params().int64(jid2)).int64(0, 0), 0);
  }
  std::cout << "[ measure ] cancel during a running child: " << took << " s (database clock)\n";
  EXPECT_LT(took, 2.0);  // SIGTERM to the child's group at once (SIGKILL after 1 s), not its 600 s
  EXPECT_TRUE(eventually([&] { return ::kill(-child, 0) != 0 && errno == ESRCH; })) << "child group " << child << " still alive";
  slow_workers.stop();
  http.stop();
}

STRAPGRAV_PG_TEST_MAIN()
