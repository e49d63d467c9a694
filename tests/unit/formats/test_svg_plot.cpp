// The SVG plot of the quality report (engine/formats/svg_plot.hpp): nice
// ticks, shape-keeping decimation, escaping, and a plot that stays within
// its point budget and breaks its line at NaN.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "engine/formats/svg_plot.hpp"

using namespace strapgrav;

TEST(SvgPlot, NiceTicksAreRoundStepsCoveringTheRange) {
  const std::vector<double> t = nice_ticks(0.13, 9.7, 6);
  ASSERT_GE(t.size(), 4u);
  const double step = t[1] - t[0];
  EXPECT_NEAR(step, 2.0, 1e-12);
  EXPECT_GE(t.front(), 0.13 - 1e-12);
  EXPECT_LE(t.back(), 9.7 + 1e-12);
  EXPECT_GT(t.back() + step, 9.7);
  const std::vector<double> small = nice_ticks(-0.0031, 0.0042, 6);
  EXPECT_NEAR(small[1] - small[0], 0.002, 1e-15);
  EXPECT_TRUE(nice_ticks(NAN, 1.0).empty());
}

TEST(SvgPlot, DecimationKeepsTheExtremes) {
  std::vector<double> y(100000);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = std::sin(static_cast<double>(i) * 1e-3);
  y[54321] = 50.0;   // a spike a stride would miss
  y[7777] = -50.0;
  const std::vector<std::size_t> idx = decimate_min_max(y, 1000);
  EXPECT_LE(idx.size(), 1000u);
  EXPECT_GE(idx.size(), 900u);
  EXPECT_TRUE(std::is_sorted(idx.begin(), idx.end()));
  EXPECT_NE(std::find(idx.begin(), idx.end(), 54321u), idx.end());
  EXPECT_NE(std::find(idx.begin(), idx.end(), 7777u), idx.end());
  EXPECT_EQ(decimate_min_max({1, 2, 3}, 1000).size(), 3u);
}

TEST(SvgPlot, EscapesTextAndBreaksLinesAtNaN) {
  EXPECT_EQ(xml_escape("a<b & \"c\"'"), "a&lt;b &amp; &quot;c&quot;&#39;");
  SvgPlot p("test", "T <1>", "x, s", "y, m");
  std::vector<double> x(50000), y(50000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<double>(i), y[i] = std::cos(x[i] * 1e-3);
  for (std::size_t i = 20000; i < 21000; ++i) y[i] = NAN;
  p.line("cos", "#00f", x, y);
  const std::string svg = p.svg();
  EXPECT_NE(svg.find("T &lt;1&gt;"), std::string::npos);
  EXPECT_NE(svg.find("data-plot=\"test\""), std::string::npos);
  const std::smatch m = [&] {
    std::smatch s;
    std::regex_search(svg, s, std::regex("class=\"series\"[^>]* d=\"([^\"]*)\""));
    return s;
  }();
  ASSERT_TRUE(m.ready() && !m.empty());
  const std::string d = m[1];
  EXPECT_EQ(std::count(d.begin(), d.end(), 'M'), 2);  // one gap: two pieces
  EXPECT_LE(static_cast<std::size_t>(std::count(d.begin(), d.end(), 'L')) + 2, kSvgMaxPointsPerPlot);
  EXPECT_EQ(d.find("nan"), std::string::npos);
}

TEST(SvgPlot, EqualAspectWidensTheAxisWithSlack) {
  // A square in lon/lat at 60°: x is drawn at half scale, so the x range shown
  // is twice the y range per pixel; both fit.
  SvgPlot p("map", "map", "lon", "lat");
  p.set_size(400, 400);
  p.set_aspect(0.5);
  p.line("", "#000", {0, 1, 1, 0, 0}, {0, 0, 1, 1, 0});
  const std::string svg = p.svg();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, std::regex("class=\"series\"[^>]* d=\"M([0-9.]+) ([0-9.]+)L([0-9.]+) ")));
  const double dx_px = std::stod(m[3]) - std::stod(m[1]);
  std::smatch n;
  ASSERT_TRUE(std::regex_search(svg, n, std::regex("L[0-9.]+ [0-9.]+L([0-9.]+) ([0-9.]+)L")));
  const double dy_px = std::stod(m[2]) - std::stod(n[2]);
  EXPECT_NEAR(dx_px / dy_px, 0.5, 0.02);
}
