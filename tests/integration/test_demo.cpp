// `strapgrav demo --quick` as the README's first command runs it (bounded:
// two short 100 Hz flights): embedded PostgreSQL in a fresh data directory,
// the campaign uploaded and processed through the HTTP API, then the closure
// table, the accuracy against the simulated truth and where to look. The
// data directory then serves the same results again with `strapgrav serve`.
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
#include <regex>
#include <sstream>
#include <thread>

#include "tests/integration/http_client.hpp"

using namespace std::chrono_literals;
using strapgrav::testing::Client;
namespace fs = std::filesystem;

namespace {

/// Runs a command with a time limit; returns (exit status, stdout + stderr).
std::pair<int, std::string> run(const std::vector<std::string>& argv, std::chrono::seconds limit) {
  int out[2];
  EXPECT_EQ(::pipe(out), 0);
  pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(out[1], 1);
    ::dup2(out[1], 2);
    ::close(out[0]);
    std::vector<char*> a;
    for (auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    ::execv(a[0], a.data());
    ::_exit(127);
  }
  ::close(out[1]);
  ::fcntl(out[0], F_SETFL, O_NONBLOCK);
  std::string text;
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  bool exited = false;
  while (!exited) {
    char buf[4096];
    for (ssize_t n; (n = ::read(out[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<std::size_t>(n));
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      for (ssize_t n; (n = ::read(out[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<std::size_t>(n));
    } else if (std::chrono::steady_clock::now() - t0 > limit) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      ::close(out[0]);
      return {-1, text};
    } else {
      std::this_thread::sleep_for(50ms);
    }
  }
  ::close(out[0]);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128, text};
}

/// The lines of `text` that start with `prefix`.
std::vector<std::string> lines_starting(const std::string& text, const std::string& prefix) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(prefix, 0) == 0) out.push_back(line);
  return out;
}

std::vector<double> numbers_in(const std::string& line) {
  std::vector<double> out;
  std::istringstream in(line);
  for (std::string w; in >> w;) {
    char* end = nullptr;
    const double v = std::strtod(w.c_str(), &end);
    if (end != w.c_str() && *end == '\0') out.push_back(v);
  }
  return out;
}

}  // namespace

TEST(Demo, QuickCampaignThroughTheServiceWithClosuresAndAccuracy) {
  char tmpl[] = "/tmp/sgdemo-XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  ::chmod(tmpl, 0755);
  const fs::path data = fs::path(tmpl) / "data";
  const std::string exe = STRAPGRAV_EXE;
  const auto t0 = std::chrono::steady_clock::now();
  auto [rc, out] = run({exe, "demo", "--quick", "--data", data.string(), "--listen", "127.0.0.1:0"}, 300s);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "[ measure ] strapgrav demo --quick: " << took << " s\n";
  ASSERT_EQ(rc, 0) << out;

  // Both flights uploaded (validated), processed, in the closure table by date.
  EXPECT_NE(out.find("uploaded "), std::string::npos) << out;
  // Per flight: a closure row and two accuracy rows (without, with the thermal correction) start with its name.
  ASSERT_EQ(lines_starting(out, "day 1 ").size() + lines_starting(out, "day 2 ").size(), 6u) << out;
  const std::size_t table = out.find("== closure table");
  const std::size_t accuracy = out.find("against the simulated truth");
  const std::size_t look = out.find("== where to look");
  ASSERT_NE(table, std::string::npos) << out;
  ASSERT_NE(accuracy, std::string::npos) << out;
  ASSERT_NE(look, std::string::npos) << out;
  ASSERT_LT(table, accuracy);
  ASSERT_LT(accuracy, look);
  const std::string closure_part = out.substr(table, accuracy - table);
  const std::string accuracy_part = out.substr(accuracy, look - accuracy);
  for (const char* day : {"day 1", "day 2"}) {
    SCOPED_TRACE(day);
    auto c = lines_starting(closure_part, day);
    ASSERT_EQ(c.size(), 1u) << closure_part;
    // day, DOY, Tmin, Tmax, closure, closure thermal, duration, drift, drift thermal
    auto v = numbers_in(c[0]);
    ASSERT_EQ(v.size(), 9u) << c[0];
    EXPECT_EQ(v[1], std::string(day) == "day 1" ? 74 : 75) << c[0];  // 2013-03-15 and -16
    EXPECT_LT(v[2], v[3]) << "sensor warms up: " << c[0];
    // The simulated Z accelerometer drifts 4 µg/°C over a warm-up of several °C:
    // mGal-level closures, which the thermal calibration reduces.
    EXPECT_GT(std::abs(v[4]), 3.0) << "closure without thermal correction: " << c[0];
    EXPECT_LT(std::abs(v[5]), 0.5 * std::abs(v[4])) << "closure with thermal correction: " << c[0];
    EXPECT_LT(std::abs(v[5]), 3.0) << "closure with thermal correction: " << c[0];
    EXPECT_GT(v[6], 0.3) << "duration: " << c[0];
    EXPECT_LT(v[6], 1.0) << "duration: " << c[0];
    EXPECT_NEAR(v[7], v[4] / v[6], 0.05 * std::abs(v[7]) + 0.01) << "drift = closure / duration: " << c[0];
    auto a = lines_starting(accuracy_part, day);
    ASSERT_EQ(a.size(), 2u) << accuracy_part;  // without and with the thermal correction
    EXPECT_NE(a[0].find("without"), std::string::npos) << a[0];
    EXPECT_NE(a[1].find("with "), std::string::npos) << a[1];
    for (const std::string& row : a) {
      // day, epochs, RMS, mean, max, RMS sigma, RMS signal, half wavelength
      auto e = numbers_in(row);
      ASSERT_EQ(e.size(), 8u) << row;
      EXPECT_GT(e[1], 100) << "epochs on the lines: " << row;
      EXPECT_GT(e[2], 0.0) << row;
      EXPECT_LT(e[2], 8.0) << "RMS dgd error against the truth: " << row;
      EXPECT_GT(e[6], 3.0 * e[2]) << "the signal stands well above the error: " << row;
    }
    // The lab's thermal BSC removes the thermal drift and the triad's
    // non-orthogonality (measured with --quick: 1.00 and 0.68 mGal).
    EXPECT_LT(numbers_in(a[1])[2], 2.0) << "RMS dgd error with the lab calibration: " << a[1];
  }
  EXPECT_EQ(lines_starting(closure_part, "RMS").size(), 1u) << closure_part;

  // The crossovers (the second flight's line crosses the first's), between
  // the closure table and the accuracy: RMS before and after, both models.
  const std::size_t crossovers = out.find("== crossovers");
  ASSERT_NE(crossovers, std::string::npos) << out;
  EXPECT_LT(table, crossovers);
  EXPECT_LT(crossovers, accuracy);
  const auto rms = lines_starting(out.substr(crossovers, accuracy - crossovers), "crossover RMS");
  ASSERT_EQ(rms.size(), 2u) << out.substr(crossovers, accuracy - crossovers);
  for (const std::string& row : rms) {
    std::smatch x;
    ASSERT_TRUE(std::regex_search(row, x, std::regex("\\(([0-9]+) of ([0-9]+) crossovers.*before ([0-9.]+) mGal.*"
                                                      "per line ([0-9.]+) mGal"))) << row;
    EXPECT_GE(std::stoi(x[2]), 1) << row;
    EXPECT_GT(std::stod(x[3]), 0.0) << row;
    EXPECT_LE(std::stod(x[4]), std::stod(x[3])) << row;
  }

  // Where to look: data directory, tokens, URLs; the service can be restarted on it.
  std::smatch m;
  const std::string where = out.substr(look);
  ASSERT_TRUE(std::regex_search(where, m, std::regex("viewer token: +(sgt_[A-Za-z0-9_-]+)"))) << where;
  const std::string viewer = m[1];
  ASSERT_TRUE(std::regex_search(where, m, std::regex("closures: +http://127\\.0\\.0\\.1:[0-9]+(/v1/campaigns/[0-9]+/closures)")))
      << where;
  const std::string closures = m[1];
  EXPECT_NE(where.find(data.string()), std::string::npos) << where;
  EXPECT_TRUE(fs::exists(data / "demo" / "flight-1" / "truth.csv"));

  const fs::path port_file = fs::path(tmpl) / "port";
  pid_t serve = ::fork();
  if (serve == 0) {
    int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 1);
    ::dup2(devnull, 2);
    ::execl(exe.c_str(), exe.c_str(), "serve", "--data", data.c_str(), "--listen", "127.0.0.1:0", "--workers", "0",
            "--port-file", port_file.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  unsigned short port = 0;
  for (int i = 0; i < 600 && port == 0; ++i) {
    std::ifstream in(port_file);
    int p = 0;
    if (in >> p && p > 0) port = static_cast<unsigned short>(p);
    else std::this_thread::sleep_for(100ms);
  }
  ASSERT_NE(port, 0);
  Client c(port, viewer);
  auto table_json = c.get(closures).json();
  ASSERT_EQ(table_json["closures"].size(), 2u) << table_json.dump();
  EXPECT_EQ(table_json["closures"][0]["flight"], "day 1");
  EXPECT_TRUE(table_json["closures"][0]["closure_mgal"].is_number());
  EXPECT_TRUE(table_json["closures"][0]["closure_thermal_mgal"].is_number());
  EXPECT_EQ(table_json["closures"][0]["calibration_method"], "thermal");
  EXPECT_EQ(c.get("/v1/flights/1/gravity?format=csv").status, 200);
  const std::string campaign = closures.substr(0, closures.rfind('/'));
  auto x = c.get(campaign + "/crossovers").json();
  EXPECT_GE(x["crossovers"].size(), 1u) << x.dump();
  EXPECT_EQ(c.get(campaign + "/products?format=xyz&adjusted=true").status, 200);
  ::kill(serve, SIGTERM);
  int status = 0;
  ::waitpid(serve, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  fs::remove_all(tmpl);
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
