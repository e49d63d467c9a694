// The dashboard at GET / (issue 15) in a real browser: `strapgrav demo
// --quick` builds and processes a simulated campaign, `strapgrav serve`
// serves it, and headless Chromium (Debian's `chromium`, --dump-dom and
// --screenshot) opens the dashboard signed in through the URL fragment. The
// closure table and the crossover statistics on the page must equal the
// API's, the profile plots must be drawn, and a wrong token must show the
// sign-in error and no data. Skipped when chromium is not installed.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <regex>
#include <string>

#include "tests/integration/child_process.hpp"
#include "tests/integration/http_client.hpp"

using namespace std::chrono_literals;
using namespace strapgrav::testing;
namespace fs = std::filesystem;

namespace {

constexpr const char* kChromium = "/usr/bin/chromium";
/// Chromium's virtual time for a page (timers run in it; waiting on the network does not count).
constexpr int kBudgetMs = 20000;

/// The campaign processed once for every test, and the serve process on it.
struct Campaign {
  fs::path dir;              ///< temporary directory (data, logs, browser profile)
  std::string viewer;        ///< viewer token
  std::string crew;          ///< crew token (queues a job that no worker takes)
  std::string cid;           ///< campaign id
  std::string fid;           ///< the first flight's id
  pid_t serve = -1;          ///< `strapgrav serve`
  unsigned short port = 0;   ///< its port
  std::string failure;       ///< why the set-up failed (empty: it worked)
};

Campaign* campaign = nullptr;

/// The first group of `re` in `text`, or "".
std::string find(const std::string& text, const std::string& re) {
  std::smatch m;
  return std::regex_search(text, m, std::regex(re)) ? std::string(m[1]) : std::string();
}

/// Runs chromium on `url`; returns what it printed on stdout.
std::string browse(const std::string& url, const std::vector<std::string>& args, const std::string& tag) {
  const fs::path out = campaign->dir / (tag + ".out");
  std::vector<std::string> argv = {"/bin/sh", "-c",
                                   "exec \"$@\" >\"$OUT\" 2>>\"$LOG\"", "sh", kChromium, "--headless", "--no-sandbox",
                                   "--disable-gpu", "--no-first-run",
                                   "--user-data-dir=" + (campaign->dir / ("profile-" + tag)).string(),
                                   "--window-size=1280,2400",
                                   "--virtual-time-budget=" + std::to_string(kBudgetMs)};
  argv.insert(argv.end(), args.begin(), args.end());
  argv.push_back(url);
  ::setenv("OUT", out.c_str(), 1);
  ::setenv("LOG", (campaign->dir / "chromium.log").c_str(), 1);
  const pid_t pid = spawn_logged(argv, campaign->dir / "chromium.log");
  const int rc = wait_exit(pid, 60s);
  EXPECT_EQ(rc, 0) << "chromium " << tag << " (log " << (campaign->dir / "chromium.log") << ")";
  return fs::exists(out) ? read_whole(out) : std::string();
}

/// The text of the cell of `html` with attributes `attrs` (e.g. data-field="closure_mgal"), after `from`.
std::string cell(const std::string& html, std::size_t from, const std::string& attrs) {
  const std::size_t at = html.find(attrs + ">", from);
  if (at == std::string::npos) return "";
  const std::size_t start = at + attrs.size() + 1;
  return html.substr(start, html.find('<', start) - start);
}

/// `j[key]`, or null when absent (a const json's operator[] must not be asked for a missing key).
nlohmann::json member(const nlohmann::json& j, const std::string& key) {
  return j.is_object() && j.contains(key) ? j.at(key) : nlohmann::json();
}

/// The dashboard's number `text` equals the API's `value` as shown (3 decimals), or both are absent.
void expect_shown(const std::string& text, const nlohmann::json& value, const std::string& what) {
  if (!value.is_number()) {
    EXPECT_EQ(text, "–") << what;
    return;
  }
  ASSERT_FALSE(text.empty()) << what << " not on the page";
  EXPECT_NEAR(std::stod(text), value.get<double>(), 0.0005 + 1e-9) << what << ": page " << text;
}

class Dashboard : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    campaign = new Campaign;
    if (!fs::exists(kChromium)) return;
    char tmpl[] = "/tmp/sgdash-XXXXXX";
    if (!::mkdtemp(tmpl)) return void(campaign->failure = "mkdtemp");
    ::chmod(tmpl, 0755);
    campaign->dir = tmpl;
    const fs::path data = campaign->dir / "data";
    const fs::path log = campaign->dir / "demo.log";
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = wait_exit(spawn_logged({STRAPGRAV_EXE, "demo", "--quick", "--data", data.string(),
                                           "--listen", "127.0.0.1:0"}, log), 300s);
    std::cout << "[ measure ] strapgrav demo --quick: "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s\n";
    const std::string out = read_whole(log);
    if (rc != 0) return void(campaign->failure = "demo failed:\n" + out);
    campaign->viewer = find(out, "viewer token: +(sgt_[A-Za-z0-9_-]+)");
    campaign->crew = find(out, "crew token: +(sgt_[A-Za-z0-9_-]+)");
    campaign->cid = find(out, "dashboard: +http://[0-9.:]+/#token=sgt_[A-Za-z0-9_-]+&campaign=([0-9]+)");
    if (campaign->viewer.empty() || campaign->cid.empty()) return void(campaign->failure = "no dashboard URL:\n" + out);
    const fs::path port_file = campaign->dir / "port";
    campaign->serve = spawn_logged({STRAPGRAV_EXE, "serve", "--data", data.string(), "--listen", "127.0.0.1:0",
                                    "--workers", "0", "--port-file", port_file.string()},
                                   campaign->dir / "serve.log");
    campaign->port = wait_port(port_file, 60s);
    if (campaign->port == 0) return void(campaign->failure = "serve did not start: " + read_whole(campaign->dir / "serve.log"));
    Client c(campaign->port, campaign->viewer);
    auto flights = c.get("/v1/campaigns/" + campaign->cid + "/flights").json();
    campaign->fid = std::to_string(flights["flights"][0]["id"].get<long>());
  }
  static void TearDownTestSuite() {
    if (campaign->serve > 0) {
      ::kill(campaign->serve, SIGTERM);
      wait_exit(campaign->serve, 30s);
    }
    if (!campaign->dir.empty() && !::testing::Test::HasFailure()) fs::remove_all(campaign->dir);
    delete campaign;
  }
  void SetUp() override {
    if (!fs::exists(kChromium)) GTEST_SKIP() << kChromium << " is not installed (deploy/install-deps.sh installs it)";
    ASSERT_TRUE(campaign->failure.empty()) << campaign->failure;
  }
  static std::string url(const std::string& token, bool flight) {
    return "http://127.0.0.1:" + std::to_string(campaign->port) + "/#token=" + token + "&campaign=" + campaign->cid +
           (flight ? "&flight=" + campaign->fid : "");
  }
};

}  // namespace

TEST_F(Dashboard, StaticFilesCarryCachingEtagAndPolicy) {
  Client c(campaign->port);  // no token: the files carry no data
  auto page = c.get("/");
  ASSERT_EQ(page.status, 200) << page.body;
  EXPECT_EQ(page.headers["content-type"], "text/html; charset=utf-8");
  EXPECT_EQ(page.headers["cache-control"], "no-cache");
  const std::string csp = page.headers["content-security-policy"];
  EXPECT_NE(csp.find("default-src 'self'"), std::string::npos) << csp;
  EXPECT_NE(csp.find("script-src 'self';"), std::string::npos) << csp;
  EXPECT_NE(csp.find("connect-src 'self'"), std::string::npos) << csp;
  EXPECT_EQ(csp.find("unsafe-inline"), std::string::npos) << csp;
  EXPECT_EQ(page.body.find("<script>"), std::string::npos) << "no inline script";
  const std::string etag = page.headers["etag"];
  ASSERT_FALSE(etag.empty());
  auto again = c.send("GET", "/", {}, {{"If-None-Match", etag}});
  EXPECT_EQ(again.status, 304);
  EXPECT_TRUE(again.body.empty());

  const std::string app = find(page.body, "src=\"(/static/[0-9a-f]{16}/app\\.js)\"");
  ASSERT_FALSE(app.empty()) << page.body;
  auto js = c.get(app);
  ASSERT_EQ(js.status, 200);
  EXPECT_EQ(js.headers["content-type"], "text/javascript; charset=utf-8");
  EXPECT_EQ(js.headers["cache-control"], "public, max-age=31536000, immutable");
  EXPECT_EQ(js.headers["x-content-type-options"], "nosniff");
  EXPECT_EQ(c.send("GET", app, {}, {{"If-None-Match", js.headers["etag"]}}).status, 304);
  const std::string bundle = app.substr(0, app.rfind('/'));
  auto css = c.get(bundle + "/uPlot.min.css");
  EXPECT_EQ(css.status, 200);
  EXPECT_EQ(css.headers["content-type"], "text/css; charset=utf-8");
  EXPECT_EQ(c.get(bundle + "/uPlot.esm.js").headers["content-type"], "text/javascript; charset=utf-8");
  EXPECT_EQ(c.get(bundle + "/nothing.js").status, 404);
  // An old bundle's URL answers the current file, but uncached.
  EXPECT_EQ(c.get("/static/0000000000000000/app.js").headers["cache-control"], "no-cache");
  EXPECT_EQ(c.get("/v1/campaigns").status, 401) << "the API still needs a token";
}

TEST_F(Dashboard, ShowsTheApiNumbersAndDrawsTheProfiles) {
  Client c(campaign->port, campaign->viewer);
  const std::string base = "/v1/campaigns/" + campaign->cid;
  const auto closures = c.get(base + "/closures").json();
  const auto bias = c.get(base + "/crossovers?model=bias").json();
  const auto drift = c.get(base + "/crossovers?model=bias-drift").json();
  const std::string dom = browse(url(campaign->viewer, true), {"--dump-dom"}, "signed-in");
  ASSERT_NE(dom.find("data-ready=\"true\""), std::string::npos) << "the page did not finish loading:\n" << dom;
  EXPECT_EQ(dom.find("signin-error"), std::string::npos);

  // The closure table: every flight's row, every number as the API gives it.
  const std::size_t table = dom.find("id=\"closure-table\"");
  ASSERT_NE(table, std::string::npos) << dom;
  ASSERT_EQ(closures["closures"].size(), 2u);
  for (const auto& row : closures["closures"]) {
    const std::size_t tr = dom.find("<tr data-flight-id=\"" + std::to_string(row["flight_id"].get<long>()) + "\"", table);
    ASSERT_NE(tr, std::string::npos) << row.dump();
    for (const char* field : {"closure_mgal", "closure_thermal_mgal", "drift_mgal_per_h", "drift_thermal_mgal_per_h",
                              "duration_h"})
      expect_shown(cell(dom, tr, std::string("data-field=\"") + field + "\""), member(row, field),
                   row["flight"].get<std::string>() + " " + field);
  }
  // The crossover statistics before/after the adjustment, both models.
  ASSERT_GE(bias["crossovers"].size(), 1u);
  const std::size_t stats = dom.find("id=\"crossover-stats\"");
  ASSERT_NE(stats, std::string::npos) << dom;
  for (const auto* x : {&bias, &drift})
    for (const char* field : {"crossovers", "used", "rejected", "rms_before_mgal", "rms_after_mgal", "sigma0"}) {
      const std::string model = (*x)["model"];
      const std::string text = cell(dom, stats, "data-model=\"" + model + "\" data-field=\"" + field + "\"");
      expect_shown(text, member(member(*x, "adjustment"), field), model + " " + field);
    }
  // The profiles: one uPlot per line, drawn with points, on a canvas with a size.
  const std::string drawn = find(dom, "class=\"plot profile\" data-line=\"[^\"]+\" data-drawn=\"([0-9]+)\"");
  ASSERT_FALSE(drawn.empty()) << "no profile drawn:\n" << dom;
  EXPECT_GT(std::stoi(drawn), 10);
  EXPECT_NE(dom.find("class=\"uplot"), std::string::npos);
  EXPECT_FALSE(find(dom, "class=\"uplot[^\"]*\"[\\s\\S]*?<canvas[^>]*width=\"([1-9][0-9]+)\"").empty()) << "uPlot's canvas";
  EXPECT_FALSE(find(dom, "id=\"map-canvas\"[^>]*data-drawn=\"([1-9][0-9]*)\"").empty()) << "the map";

  const fs::path png = campaign->dir / "dashboard.png";
  browse(url(campaign->viewer, true), {"--screenshot=" + png.string()}, "screenshot");
  ASSERT_TRUE(fs::exists(png));
  const std::string image = read_whole(png);
  EXPECT_EQ(image.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_GT(image.size(), 30000u) << "a page with tables and plots, not a blank one";
  std::cout << "[ measure ] screenshot " << png << ": " << image.size() << " bytes\n";
  const fs::path keep = fs::path(STRAPGRAV_BINARY_DIR) / "dashboard.png";
  fs::copy_file(png, keep, fs::copy_options::overwrite_existing);
}

TEST_F(Dashboard, WrongTokenShowsTheSignInErrorAndNoData) {
  const std::string dom = browse(url("sgt_wrong_token", true), {"--dump-dom"}, "wrong-token");
  ASSERT_NE(dom.find("id=\"signin-error\""), std::string::npos) << dom;
  EXPECT_NE(dom.find("refused"), std::string::npos) << dom;
  for (const char* data : {"closure-table", "crossover-stats", "data-flight-id", "data-value", "uplot", "map-canvas"})
    EXPECT_EQ(dom.find(data), std::string::npos) << data << " shown with a wrong token";
  const std::string none = browse("http://127.0.0.1:" + std::to_string(campaign->port) + "/", {"--dump-dom"}, "no-token");
  EXPECT_NE(none.find("id=\"signin\""), std::string::npos) << none;
  EXPECT_EQ(none.find("closure-table"), std::string::npos);
}

TEST_F(Dashboard, PollsAnUnfinishedJobEveryTwoSecondsAtMost) {
  // serve runs without workers: a job queued now stays queued while the page is open.
  Client crew(campaign->port, campaign->crew);
  auto queued = crew.post("/v1/flights/" + campaign->fid + "/jobs", nlohmann::json{{"config", nlohmann::json::object()}});
  ASSERT_EQ(queued.status, 202) << queued.body;
  const long jid = queued.json()["job_id"].get<long>();
  const std::string dom = browse(url(campaign->viewer, false), {"--dump-dom"}, "polling");
  ASSERT_NE(dom.find("data-ready=\"true\""), std::string::npos) << dom;
  EXPECT_NE(dom.find("data-job-id=\"" + std::to_string(jid) + "\" data-state=\"queued\""), std::string::npos) << dom;
  const std::string polls = find(dom, "data-polls=\"([0-9]+)\"");
  ASSERT_FALSE(polls.empty()) << "the unfinished job was not polled:\n" << dom;
  // One request per 2 s per flight (issue 15: below 2 per second), and it does poll.
  std::cout << "[ measure ] " << polls << " polls of the queued job in " << kBudgetMs / 1000 << " s of page time\n";
  EXPECT_GE(std::stoi(polls), 3);
  EXPECT_LE(std::stoi(polls), kBudgetMs / 2000 + 1);
  EXPECT_EQ(dom.find("data-polls", dom.find("data-polls") + 1), std::string::npos) << "only the flight with a queued job polls";
  EXPECT_EQ(crew.send("POST", "/v1/jobs/" + std::to_string(jid) + "/cancel").status, 202);
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
