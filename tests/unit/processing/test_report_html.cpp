// report.html (engine/processing/report_html.hpp) of a short simulated
// flight: one well-formed page (checked by Python's html.parser and
// xml.dom, check_report_html.py), every plot present and drawn with finite
// coordinates, nothing referenced off the page, the closure and line count
// equal the run's; and, when Debian's chromium is installed, the page
// rendered offline (no proxy reachable) still has every plot and its
// screenshot is not blank.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "engine/processing/process.hpp"
#include "engine/processing/process_outputs.hpp"
#include "engine/processing/report_html.hpp"
#include "engine/simulation/simulator.hpp"
#include "tests/unit/processing/simulated_flight.hpp"

using namespace strapgrav;
namespace fs = std::filesystem;

namespace {

/// GNSS fixes made outliers (50 m up) in flight, for the gate to reject.
constexpr double kOutlierFractions[] = {0.35, 0.55};

/// Two 12-km lines with parking before and after (a few seconds to process),
/// with two GNSS height outliers.
const ProcessResult& flight() {
  static const ProcessResult r = [] {
    Scenario s;
    s.seed = 7;
    s.airport.static_pre_s = 300;
    s.airport.static_post_s = 300;
    s.airport.taxi_m = 300;
    s.pattern.lines = 2;
    s.pattern.length_km = 12;
    s.pattern.spacing_km = 3;
    s.pattern.ties = 0;
    s.pattern.altitude_m = 1500;
    s.pattern.start_lat_deg = 50.03;
    s.pattern.start_lon_deg = 10.03;
    s.gravity.origin_lat_deg = 50.1;
    s.gravity.origin_lon_deg = 10.1;
    s.gravity.extent_km = 60;
    s.gravity.seed = 7;
    s.imu = imu_profile("navigation-grade");
    const Simulation sim(s);
    const SimulatedRecordings rec = simulate_to_memory(sim);
    FlightData d = test::flight_data(rec, s);
    for (double f : kOutlierFractions) d.gnss[static_cast<std::size_t>(f * static_cast<double>(d.gnss.size()))].h_m += 50.0;
    return process_flight(d, processing_config_from_json(processing_config_for(sim)));
  }();
  return r;
}

fs::path temp_dir(const char* what) {
  const fs::path d = fs::temp_directory_path() / (std::string("strapgrav-") + what + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs a command; its stdout, and the exit status in `status`.
std::string run(const std::string& cmd, int& status) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) {
    status = -1;
    return out;
  }
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  status = ::pclose(p);
  return out;
}

bool have(const char* program) {
  int status = 0;
  run(std::string("command -v ") + program + " >/dev/null 2>&1", status);
  return status == 0;
}

/// Every plot the report must have: the fixed ones, one per line, one per parked period.
std::set<std::string> expected_plots(const ProcessResult& r) {
  std::set<std::string> names(report_plot_names().begin(), report_plot_names().end());
  for (const LineSummary& l : r.products.lines) names.insert(std::string("line-").append(l.id));
  for (std::size_t k = 0; k < r.statics.size(); ++k) names.insert(std::string("parked-").append(std::to_string(k + 1)));
  return names;
}

/// The data-plot names on a page.
std::set<std::string> plots_on(const std::string& html) {
  std::set<std::string> names;
  const std::regex re("data-plot=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), re); it != std::sregex_iterator(); ++it)
    names.insert((*it)[1]);
  return names;
}

const fs::path& written_report() {
  static const fs::path p = [] {
    const fs::path d = temp_dir("report");
    nlohmann::json extra = {{"software", {{"name", "strapgrav"}, {"version", "9.9.9"}}},
                            {"inputs", {{{"role", "imu"}, {"file", "imu.csv"}, {"format", "csv"},
                                         {"sha256", std::string(64, 'a')}}}},
                            {"flight", "F<7>"}};
    write_process_outputs(flight(), default_processing_config(), d.string(), extra, true);
    return d / "report.html";
  }();
  return p;
}

}  // namespace

TEST(ReportHtml, IsOneSelfContainedPageWithEveryPlotDrawn) {
  const ProcessResult& r = flight();
  ASSERT_GE(r.products.lines.size(), 2u);
  ASSERT_GE(r.statics.size(), 2u);
  ASSERT_FALSE(r.innovations.empty());
  ASSERT_TRUE(r.products.closure.valid) << r.products.closure.note;
  const std::string html = read_text(written_report());
  std::printf("report.html: %zu bytes, %zu lines, %zu parked periods, %zu innovations\n", html.size(),
              r.products.lines.size(), r.statics.size(), r.innovations.size());
  EXPECT_LT(html.size(), 1u << 20);  // decimated: well under a megabyte
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("Content-Security-Policy\" content=\"default-src 'none'"), std::string::npos);
  // Nothing referenced off the page: the only URL is the SVG namespace.
  const std::regex url("(https?:)?//[A-Za-z0-9.-]+\\.[A-Za-z]{2,}");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), url); it != std::sregex_iterator(); ++it)
    EXPECT_EQ((*it)[0], "http://www.w3.org") << "external reference " << (*it)[0];
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<img"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  // Every path is drawn with numbers only (no nan or inf slipped through).
  const std::regex path_data(" d=\"([^\"]*)\"");
  std::size_t drawn = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), path_data); it != std::sregex_iterator(); ++it, ++drawn)
    EXPECT_TRUE(std::regex_match((*it)[1].str(), std::regex("[MLZ0-9. -]*"))) << (*it)[1].str().substr(0, 80);
  EXPECT_GE(drawn, expected_plots(r).size());
  EXPECT_EQ(plots_on(html), expected_plots(r));
  // The flight's name is escaped, the header carries the provenance.
  EXPECT_NE(html.find("F&lt;7&gt;"), std::string::npos);
  EXPECT_NE(html.find(std::string(64, 'a')), std::string::npos);
  EXPECT_NE(html.find("strapgrav 9.9.9"), std::string::npos);
  // The numbers equal the run's.
  char closure[64];
  std::snprintf(closure, sizeof closure, "<span id=\"closure-mgal\">%.3f</span>", r.products.closure.closure_mgal);
  EXPECT_NE(html.find(closure), std::string::npos) << closure;
  EXPECT_NE(html.find("<span id=\"line-count\">" + std::to_string(r.products.lines.size()) + "</span>"),
            std::string::npos);
  for (const LineSummary& l : r.products.lines) {
    char stats[96];
    std::snprintf(stats, sizeof stats, "mean %.2f mGal, RMS %.2f mGal", l.mean_mgal.z(), l.rms_mgal.z());
    EXPECT_NE(html.find(stats), std::string::npos) << l.id << ": " << stats;
  }
  // Another parser: balanced tags, each <svg> well-formed XML and drawn.
  if (!have("python3")) GTEST_SKIP() << "python3 not installed: the parser check is skipped";
  int status = 0;
  const std::string listed = run("python3 " STRAPGRAV_SOURCE_DIR "/tests/unit/processing/check_report_html.py " +
                                     written_report().string() + " 2>&1",
                                 status);
  ASSERT_EQ(status, 0) << listed;
  std::set<std::string> checked;
  std::istringstream lines(listed);
  for (std::string name; std::getline(lines, name);) checked.insert(name);
  EXPECT_EQ(checked, expected_plots(r));
}

// The filter's record of the position updates: one per update, in time
// order, the accepted ones as many as the filter counted, the outliers rejected.
TEST(ReportHtml, InnovationRecordsAreEveryPositionUpdate) {
  const ProcessResult& r = flight();
  std::size_t accepted = 0, rejected = 0;
  for (std::size_t i = 0; i < r.innovations.size(); ++i) {
    const InnovationRecord& x = r.innovations[i];
    (x.accepted ? accepted : rejected) += 1;
    EXPECT_TRUE(std::isfinite(x.norm_m) && std::isfinite(x.chi2));
    if (i > 0) {
      EXPECT_GE(x.time_s, r.innovations[i - 1].time_s);
    }
    if (!x.accepted) {
      EXPECT_GT(x.norm_m, 20.0) << "rejected at " << x.time_s;
    }
  }
  EXPECT_EQ(accepted, r.statistics.position_updates);
  EXPECT_EQ(rejected, std::size(kOutlierFractions));
  EXPECT_LE(r.innovations.size(), r.gnss_fixes);
  const std::string html = read_text(written_report());
  EXPECT_NE(html.find("rejected (" + std::to_string(rejected) + ")"), std::string::npos);
}

// A run with nothing to plot (no epochs, fixes, lines or parked periods)
// still gives a page, each empty plot saying why instead of a blank frame.
TEST(ReportHtml, AnEmptyRunSaysWhatIsMissing) {
  ProcessResult r;
  r.products.closure.note = "no static period";
  const std::string html = report_html(r, nlohmann::json::object());
  EXPECT_EQ(plots_on(html), expected_plots(r));
  EXPECT_NE(html.find("no epochs"), std::string::npos);
  EXPECT_NE(html.find("no GNSS position updates"), std::string::npos);
  EXPECT_NE(html.find("no sensor temperature"), std::string::npos);
  EXPECT_NE(html.find("not available</span> (no static period)"), std::string::npos);
  EXPECT_NE(html.find("no lines found"), std::string::npos);
}

TEST(ReportHtml, WrittenOnlyWithTheFlagOrTheConfigKey) {
  const fs::path d = temp_dir("noreport");
  write_process_outputs(flight(), default_processing_config(), d.string());
  EXPECT_TRUE(fs::exists(d / "report.json"));
  EXPECT_FALSE(fs::exists(d / "report.html"));
  // The config's output.report_html asks for it always (as --report does).
  ProcessingConfig always = default_processing_config();
  always.output_report_html = true;
  write_process_outputs(flight(), always, d.string());
  EXPECT_TRUE(fs::exists(d / "report.html"));
  EXPECT_TRUE(processing_config_from_json(nlohmann::json{{"output", {{"report_html", true}}}}).output_report_html);
}

// Issue 15's acceptance: report.html opens in Chromium without network
// access and every plot is drawn. Any fetch would go to a proxy nobody
// listens on; the DOM Chromium built must still hold every plot.
TEST(ReportHtml, ChromiumRendersItOffline) {
  if (!have("chromium")) GTEST_SKIP() << "chromium not installed (deploy/install-deps.sh installs it)";
  const fs::path d = temp_dir("chromium");
  const std::string flags = "chromium --headless --no-sandbox --disable-gpu --proxy-server=127.0.0.1:9 "
                            "--no-first-run --user-data-dir=" + (d / "profile").string() + " ";
  const std::string url = "file://" + written_report().string();
  int status = 0;
  const std::string dom = run(flags + "--dump-dom " + url + " 2>/dev/null", status);
  ASSERT_EQ(status, 0);
  EXPECT_EQ(plots_on(dom), expected_plots(flight()));
  EXPECT_NE(dom.find("<path"), std::string::npos);
  const fs::path png = d / "report.png";
  run(flags + "--window-size=800,1400 --screenshot=" + png.string() + " " + url + " >/dev/null 2>&1", status);
  ASSERT_TRUE(fs::exists(png));
  EXPECT_GT(fs::file_size(png), 20000u);
  if (!have("python3")) return;
  const std::string colours =
      run("python3 " STRAPGRAV_SOURCE_DIR "/tests/unit/processing/check_report_html.py --png " + png.string(), status);
  ASSERT_EQ(status, 0) << colours;
  std::printf("screenshot: %ju bytes, %s distinct colours (sampled)\n", static_cast<std::uintmax_t>(fs::file_size(png)),
              colours.substr(0, colours.find('\n')).c_str());
  EXPECT_GT(std::stoi(colours), 16);  // plots in colour, not a blank page
}
