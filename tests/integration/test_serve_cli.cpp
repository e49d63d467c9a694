// The `strapgrav serve`, `worker` and `token create` commands as a user runs
// them: embedded PostgreSQL created in a fresh data directory, a token made
// while the service runs, SIGTERM shutdown stopping the database, reuse of
// the cluster on the next start.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include "engine/formats/rtklib_pos.hpp"
#include "engine/formats/series_files.hpp"
#include "tests/integration/child_process.hpp"
#include "tests/integration/http_client.hpp"

using namespace std::chrono_literals;
using strapgrav::testing::Client;
using strapgrav::testing::wait_exit;
namespace fs = std::filesystem;

namespace {

/// Runs a command, returns (exit status, stdout).
std::pair<int, std::string> run(const std::vector<std::string>& argv) {
  int out[2];
  EXPECT_EQ(::pipe(out), 0);
  pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(out[1], 1);
    ::close(out[0]);
    int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 2);
    std::vector<char*> a;
    for (auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    ::execv(a[0], a.data());
    ::_exit(127);
  }
  ::close(out[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = ::read(out[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<std::size_t>(n));
  ::close(out[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128, text};
}

std::string last_line(const std::string& s) {
  std::istringstream in(s);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

pid_t spawn(const std::vector<std::string>& argv, const fs::path& log) {
  pid_t pid = ::fork();
  if (pid == 0) {
    int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> a;
    for (auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    ::execv(a[0], a.data());
    ::_exit(127);
  }
  return pid;
}

unsigned short wait_port(const fs::path& file, std::chrono::seconds limit) {
  auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < limit) {
    std::ifstream in(file);
    int p = 0;
    if (in >> p && p > 0) return static_cast<unsigned short>(p);
    std::this_thread::sleep_for(50ms);
  }
  return 0;
}

/// Uploads an SGB and an IMR IMU file and an RTKLIB .pos GNSS file (found by
/// content, as `process` finds them) to FLIGHT: each is stored whole.
void expect_every_field_format_accepted(Client& c, const std::string& flight, const fs::path& tmp) {
  std::vector<strapgrav::ImuSample> imu(300);
  for (std::size_t k = 0; k < imu.size(); ++k)
    imu[k] = {345600.0 + 0.01 * static_cast<double>(k + 1), {0.0, 0.0, -0.098}, {1e-7, 0.0, 0.0}, 25.0};
  std::vector<strapgrav::GnssFix> gnss(30);
  for (std::size_t k = 0; k < gnss.size(); ++k) {
    gnss[k].time_s = 345600.0 + static_cast<double>(k);
    gnss[k].lat_rad = 0.87;
    gnss[k].lon_rad = 0.17;
    gnss[k].h_m = 100.0;
  }
  fs::create_directories(tmp);
  auto bytes_of = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream b;
    b << in.rdbuf();
    return b.str();
  };
  for (auto [format, kind] : {std::pair{strapgrav::ImuFormat::kSgb, "sgb"}, std::pair{strapgrav::ImuFormat::kImr, "imr"}}) {
    strapgrav::write_imu_file((tmp / kind).string(), format, imu);
    const std::string body = bytes_of(tmp / kind);
    auto r = c.send("PUT", flight + "/imu", body);
    EXPECT_EQ(r.status / 100, 2) << kind << ": " << r.body;
    EXPECT_EQ(c.get(flight + "/imu").json()["complete"]["total_bytes"], body.size()) << kind;
  }
  strapgrav::write_rtklib_pos(gnss, false, (tmp / "pos").string());
  const std::string pos = bytes_of(tmp / "pos");
  auto r = c.send("PUT", flight + "/gnss", pos);
  EXPECT_EQ(r.status / 100, 2) << r.body;
  EXPECT_EQ(c.get(flight + "/gnss").json()["complete"]["total_bytes"], pos.size());
}

/// `strapgrav token revoke ID` while serve runs: the token is refused once
/// its cache entry expires (5 s, README "Tokens") -- polled for up to 60 s,
/// bounded with room for a loaded CI -- and a second revoke fails.
void expect_cli_revocation_refused(const std::string& exe, const fs::path& data, unsigned short port) {
  auto [rc, out] = run({exe, "token", "create", "--role", "admin", "--org", "ops", "--data", data.string()});
  ASSERT_EQ(rc, 0) << out;
  Client admin(port, last_line(out));
  auto made = admin.post("/v1/tokens", {{"role", "viewer"}, {"org", "field"}});
  ASSERT_EQ(made.status, 201) << made.body;
  const std::string id = std::to_string(made.json()["id"].get<std::int64_t>());
  Client victim(port, made.json()["token"].get<std::string>());
  ASSERT_EQ(victim.get("/v1/campaigns").status, 200);
  EXPECT_EQ(run({exe, "token", "revoke", id, "--data", data.string()}).first, 0);
  const auto t0 = std::chrono::steady_clock::now();
  int status = 200;
  while (status != 401 && std::chrono::steady_clock::now() - t0 < 60s) {
    status = victim.get("/v1/campaigns").status;
    if (status != 401) std::this_thread::sleep_for(100ms);
  }
  EXPECT_EQ(status, 401);
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "[ measure ] revoked token refused after " << took_s << " s (token cache 5 s)\n";
  EXPECT_LT(took_s, 20.0);  // 5 s cache + a lookup: bounded (the cache does expire), with room for a loaded CI
  EXPECT_NE(run({exe, "token", "revoke", id, "--data", data.string()}).first, 0);
  EXPECT_NE(run({exe, "token", "revoke", "999999", "--data", data.string()}).first, 0);
}

}  // namespace

TEST(ServeCli, EmbeddedDatabaseTokenWhileRunningSigtermAndReuse) {
  char tmpl[] = "/tmp/sgserve-XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  ::chmod(tmpl, 0755);
  const fs::path dir = tmpl;
  const fs::path data = dir / "data";
  const std::string exe = STRAPGRAV_EXE;

  for (int round = 0; round < 2; ++round) {
    const std::string nr = std::to_string(round);
    SCOPED_TRACE(nr);
    fs::remove(dir / "port");
    pid_t serve = spawn({exe, "serve", "--data", data.string(), "--listen", "127.0.0.1:0", "--workers", "1",
                         "--port-file", (dir / "port").string()},
                        dir / (nr + ".log"));
    unsigned short port = wait_port(dir / "port", 60s);
    ASSERT_NE(port, 0) << "serve did not start";
    EXPECT_TRUE(fs::exists(data / "pg" / "PG_VERSION"));
    // A token made while the service runs, printed on the last line.
    auto [rc, out] = run({exe, "token", "create", "--role", "crew", "--org", "field", "--data", data.string()});
    ASSERT_EQ(rc, 0) << out;
    const std::string token = last_line(out);
    EXPECT_EQ(token.rfind("sgt_", 0), 0u) << out;
    Client c(port, token);
    EXPECT_EQ(c.get("/healthz").status, 200);
    auto created = c.post("/v1/campaigns", {{"name", nr},
                                            {"imu", {{"model", "m"}, {"serial", "s"}}},
                                            {"lever_arm_m", {0, 0, 0}}});
    EXPECT_EQ(created.status, 201) << created.body;
    auto listed = c.get("/v1/campaigns").json();
    EXPECT_EQ(listed["campaigns"].size(), static_cast<std::size_t>(round + 1));  // data survived the restart
    EXPECT_EQ(Client(port).get("/v1/campaigns").status, 401);
    if (round == 0) expect_cli_revocation_refused(exe, data, port);
    // The engine's config parser checks a job's config when it is queued.
    auto fl = c.post("/v1/campaigns/" + std::to_string(created.json()["id"].get<std::int64_t>()) + "/flights",
                     {{"name", "f"}, {"date", "2024-01-02"}, {"reference", nlohmann::json::array()}});
    ASSERT_EQ(fl.status, 201) << fl.body;
    const std::string flight = "/v1/flights/" + std::to_string(fl.json()["id"].get<std::int64_t>());
    const std::string imu_header = "time_s,dvx_mps,dvy_mps,dvz_mps,dthx_rad,dthy_rad,dthz_rad\n";
    const std::string good_imu = imu_header + "1,0,0,-0.098,0,0,0\n2,0,0,-0.098,0,0,0\n";
    EXPECT_EQ(c.send("PUT", flight + "/imu", good_imu).status, 201);
    EXPECT_EQ(c.send("PUT", flight + "/gnss", "time_s,lat_deg,lon_deg,h_m\n1,50,10,100\n").status, 201);
    // Every format `process` reads is accepted by both upload routes.
    expect_every_field_format_accepted(c, flight, data / "formats");
    EXPECT_EQ(c.send("PUT", flight + "/imu", good_imu).status / 100, 2);
    EXPECT_EQ(c.send("PUT", flight + "/gnss", "time_s,lat_deg,lon_deg,h_m\n1,50,10,100\n").status / 100, 2);
    // Uploads are read by the engine's readers: a file that does not parse is
    // refused with the reader's message (upload, line, column) and leaves
    // nothing behind; the stored good file stays.
    {
      auto r = c.send("PUT", flight + "/imu", imu_header + "1,0,0,-0.098,0,0,0\n2,0,0,x,0,0,0\n");
      EXPECT_EQ(r.status, 422) << r.body;
      EXPECT_EQ(r.code(), "invalid_file");
      const std::string m = r.json()["error"]["message"];
      EXPECT_NE(m.find("flight " + std::to_string(fl.json()["id"].get<std::int64_t>()) +
                       " imu upload:3: column 'dvz_mps': not a number: 'x'"),
                std::string::npos)
          << m;
      auto st = c.get(flight + "/imu").json();
      EXPECT_TRUE(st["partial"].is_null()) << st.dump();
      EXPECT_EQ(st["complete"]["total_bytes"], good_imu.size()) << st.dump();
      auto g = c.send("PUT", flight + "/gnss", "time_s,lat_deg,lon_deg\n1,50,10\n");
      EXPECT_EQ(g.status, 422) << g.body;
      EXPECT_NE(g.body.find("gnss upload:1: header: missing required column 'h_m'"), std::string::npos) << g.body;
      auto b = c.send("PUT", flight + "/gnss", std::string("\x01\x02binary", 8));
      EXPECT_EQ(b.status, 422) << b.body;
      EXPECT_NE(b.body.find("not a GNSS file of a known format"), std::string::npos) << b.body;
      EXPECT_NE(b.body.find("binary"), std::string::npos) << b.body;
      auto bi = c.send("PUT", flight + "/imu", std::string("\x01\x02binary\x00garbage", 16));
      EXPECT_EQ(bi.status, 422) << bi.body;
      EXPECT_NE(bi.body.find("not an IMU file of a known format"), std::string::npos) << bi.body;
      auto e = c.send("PUT", flight + "/imu", imu_header);
      EXPECT_EQ(e.status, 422) << e.body;
      EXPECT_NE(e.body.find("no data rows"), std::string::npos) << e.body;
      // Resumed uploads are validated whole: the stored part and the new one.
      std::string rows;
      for (int i = 1; i <= 3000; ++i) rows += std::to_string(i) + ".5,0.001,0,-0.098,0,0,0\n";
      const std::string whole = imu_header + rows;
      const std::size_t cut = whole.size() / 2 + 3;  // mid-line
      auto range = [&](std::size_t from, std::size_t to, std::size_t total) {
        return std::map<std::string, std::string>{
            {"Content-Range", "bytes " + std::to_string(from) + "-" + std::to_string(to - 1) + "/" + std::to_string(total)}};
      };
      auto p1 = c.send("PUT", flight + "/imu", whole.substr(0, cut), range(0, cut, whole.size()));
      EXPECT_EQ(p1.status, 202) << p1.body;
      auto p2 = c.send("PUT", flight + "/imu", whole.substr(cut), range(cut, whole.size(), whole.size()));
      EXPECT_EQ(p2.status, 201) << p2.body;
      std::string bad_rows = whole;
      const std::size_t at = bad_rows.find("2900.5,0.001");
      ASSERT_NE(at, std::string::npos);
      bad_rows.replace(at + 7, 5, "0.0x1");  // line 2901 (header is line 1)
      auto b1 = c.send("PUT", flight + "/imu", bad_rows.substr(0, cut), range(0, cut, bad_rows.size()));
      EXPECT_EQ(b1.status, 202) << b1.body;
      auto b2 = c.send("PUT", flight + "/imu", bad_rows.substr(cut), range(cut, bad_rows.size(), bad_rows.size()));
      EXPECT_EQ(b2.status, 422) << b2.body;
      EXPECT_NE(b2.body.find("imu upload:2901: column 'dvx_mps': not a number: '0.0x1'"), std::string::npos) << b2.body;
      EXPECT_EQ(c.get(flight + "/imu").json()["complete"]["total_bytes"], whole.size());
      auto state = c.get(flight).json();
      EXPECT_TRUE(state["uploads"]["gnss"]["partial"].is_null()) << state.dump();
      EXPECT_FALSE(state["uploads"]["gnss"]["complete"].is_null()) << state.dump();
    }
    auto bad = c.post(flight + "/jobs", {{"config", {{"filter", {{"lenght_s", 100}}}}}});
    EXPECT_EQ(bad.status, 400) << bad.body;
    EXPECT_EQ(bad.field(), "config.filter.lenght_s") << bad.body;
    // A job's config may not make the server open a file of its choice.
    auto plan = c.post(flight + "/jobs", {{"config", {{"lines", {{"plan", "/etc/passwd"}}}}}});
    EXPECT_EQ(plan.status, 400) << plan.body;
    EXPECT_EQ(plan.field(), "config.lines.plan") << plan.body;
    EXPECT_EQ(plan.body.find("root:"), std::string::npos) << plan.body;
    // Calibration documents are checked by the engine's strict reader when stored.
    auto cal = c.post("/v1/calibrations", {{"method", "thermal"}, {"imu_serial", "s"}, {"document", {{"format", "nonsense"}}}});
    EXPECT_EQ(cal.status, 400) << cal.body;
    EXPECT_EQ(cal.field().rfind("document.", 0), 0u) << cal.body;
    // SIGTERM: graceful exit, embedded PostgreSQL stopped.
    ::kill(serve, SIGTERM);
    EXPECT_EQ(wait_exit(serve, 60s), 0);
    EXPECT_FALSE(fs::exists(data / "pg" / "postmaster.pid"));
  }

  // `worker` on the same data directory starts, and stops on SIGTERM.
  pid_t worker = spawn({exe, "worker", "--data", data.string(), "--workers", "1"}, dir / "worker.log");
  // Started once its pool logs its slots (not after a fixed 3 s a loaded machine may not give it).
  bool started = false;
  for (auto t0 = std::chrono::steady_clock::now(); !started && std::chrono::steady_clock::now() - t0 < 60s;) {
    started = strapgrav::testing::read_whole(dir / "worker.log").find(" slots, lease ") != std::string::npos;
    if (!started) std::this_thread::sleep_for(50ms);
  }
  EXPECT_TRUE(started) << strapgrav::testing::read_whole(dir / "worker.log");
  ::kill(worker, SIGTERM);
  EXPECT_EQ(wait_exit(worker, 60s), 0);
  EXPECT_FALSE(fs::exists(data / "pg" / "postmaster.pid"));

  // Bad input: one-line reason, non-zero exit.
  EXPECT_NE(run({exe, "token", "create", "--role", "pilot", "--data", data.string()}).first, 0);
  EXPECT_NE(run({exe, "serve", "--listen", "nonsense", "--data", data.string()}).first, 0);
  fs::remove_all(dir);
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
