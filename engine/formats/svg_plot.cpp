#include "engine/formats/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace strapgrav {

namespace {

constexpr double kLeftPx = 66, kRightPx = 14, kTopPx = 30, kBottomPx = 40;

/// A coordinate with one decimal (0.1 px is below what a screen shows).
std::string px(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

/// Appends a path command with its point ("M12.3 45.6").
void point(std::string& out, char command, double x, double y) {
  out += command;
  out += px(x);
  out += ' ';
  out += px(y);
}

/// A tick label with as many decimals as the step needs.
std::string tick_text(double v, double step) {
  const int decimals = step > 0 ? std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9))) : 0;
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", std::min(decimals, 9), std::abs(v) < step * 1e-6 ? 0.0 : v);
  return buf;
}

/// Heckbert's nice number: 1, 2, 5 or 10 × 10^k near x (rounded or ceiling).
double nice_number(double x, bool round) {
  const double e = std::floor(std::log10(x));
  const double f = x / std::pow(10.0, e);
  double n;
  if (round)
    n = f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10;
  else
    n = f <= 1 ? 1 : f <= 2 ? 2 : f <= 5 ? 5 : 10;
  return n * std::pow(10.0, e);
}

}  // namespace

std::string xml_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::vector<double> nice_ticks(double lo, double hi, int approx_count) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {};
  if (hi <= lo) return {lo};
  const double range = nice_number(hi - lo, false);
  const double step = nice_number(range / std::max(1, approx_count - 1), true);
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + step * 1e-9; t += step) ticks.push_back(t);
  return ticks;
}

std::vector<std::size_t> decimate_min_max(const std::vector<double>& y, std::size_t max_points) {
  std::vector<std::size_t> idx;
  if (y.size() <= max_points || max_points < 4) {
    idx.resize(y.size());
    for (std::size_t i = 0; i < y.size(); ++i) idx[i] = i;
    return idx;
  }
  const std::size_t buckets = max_points / 2;
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t i0 = b * y.size() / buckets, i1 = (b + 1) * y.size() / buckets;
    std::size_t lo = i1, hi = i1, gap = i1;
    for (std::size_t i = i0; i < i1; ++i) {
      if (!std::isfinite(y[i])) {
        if (gap == i1) gap = i;
        continue;
      }
      if (lo == i1 || y[i] < y[lo]) lo = i;
      if (hi == i1 || y[i] > y[hi]) hi = i;
    }
    // Keep a gap so that a NaN stretch still breaks the line.
    std::vector<std::size_t> keep;
    for (std::size_t k : {lo, hi, gap})
      if (k != i1 && std::find(keep.begin(), keep.end(), k) == keep.end()) keep.push_back(k);
    std::sort(keep.begin(), keep.end());
    idx.insert(idx.end(), keep.begin(), keep.end());
  }
  return idx;
}

SvgPlot::SvgPlot(std::string id, std::string title, std::string x_label, std::string y_label)
    : id_(std::move(id)), title_(std::move(title)), x_label_(std::move(x_label)), y_label_(std::move(y_label)) {}

void SvgPlot::set_size(double width_px, double height_px) {
  width_px_ = width_px;
  height_px_ = height_px;
}

void SvgPlot::set_aspect(double x_scale) { x_scale_ = x_scale; }

void SvgPlot::line(const std::string& label, const std::string& color, const std::vector<double>& x,
                   const std::vector<double>& y, double width_px) {
  series_.push_back({Series::Kind::kLine, label, color, "", x, y, {}, width_px, {}});
}

void SvgPlot::band(const std::string& label, const std::string& color, const std::vector<double>& x,
                   const std::vector<double>& lo, const std::vector<double>& hi) {
  series_.push_back({Series::Kind::kBand, label, color, "", x, lo, hi, 0, {}});
}

void SvgPlot::markers(const std::string& label, const std::string& color, const std::string& shape,
                      const std::vector<double>& x, const std::vector<double>& y, double size_px,
                      const std::vector<std::string>& tooltips) {
  series_.push_back({Series::Kind::kMarkers, label, color, shape, x, y, {}, size_px, tooltips});
}

void SvgPlot::label(double x, double y, const std::string& text, const std::string& color) {
  labels_.push_back({x, y, text, color});
}

/// Data ranges and the data-to-pixel mapping of the plot area.
struct SvgPlot::Frame {
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;           ///< data range
  double left = 0, top = 0, width = 1, height = 1;  ///< plot area, px
  [[nodiscard]] double px_x(double x) const { return left + (x - x0) / (x1 - x0) * width; }
  [[nodiscard]] double px_y(double y) const { return top + height - (y - y0) / (y1 - y0) * height; }
};

SvgPlot::Frame SvgPlot::frame() const {
  Frame f;
  f.left = kLeftPx;
  f.top = kTopPx;
  f.width = width_px_ - kLeftPx - kRightPx;
  f.height = height_px_ - kTopPx - kBottomPx;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  auto take = [&](const std::vector<double>& xs, const std::vector<double>& ys) {
    for (std::size_t i = 0; i < std::min(xs.size(), ys.size()); ++i)
      if (std::isfinite(xs[i]) && std::isfinite(ys[i])) {
        x0 = std::min(x0, xs[i]), x1 = std::max(x1, xs[i]);
        y0 = std::min(y0, ys[i]), y1 = std::max(y1, ys[i]);
      }
  };
  for (const Series& s : series_) {
    take(s.x, s.y);
    if (s.kind == Series::Kind::kBand) take(s.x, s.y2);
  }
  for (const Label& l : labels_) take({l.x}, {l.y});
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  // A flat range gets a unit (or 1 %) span; every range a 4 % margin.
  auto widen = [](double& lo, double& hi) {
    if (hi - lo <= 1e-12 * std::max(1.0, std::abs(lo))) {
      const double d = std::max(1e-6, std::abs(lo) * 0.01);
      lo -= d, hi += d;
    }
    const double m = 0.04 * (hi - lo);
    lo -= m, hi += m;
  };
  widen(x0, x1);
  widen(y0, y1);
  if (x_scale_ > 0) {
    // Equal scale: the axis with slack gets a wider range, centred.
    const double k = std::min(f.width / ((x1 - x0) * x_scale_), f.height / (y1 - y0));
    const double xs = f.width / (k * x_scale_), ys = f.height / k;
    const double xc = 0.5 * (x0 + x1), yc = 0.5 * (y0 + y1);
    x0 = xc - xs / 2, x1 = xc + xs / 2, y0 = yc - ys / 2, y1 = yc + ys / 2;
  }
  f.x0 = x0, f.x1 = x1, f.y0 = y0, f.y1 = y1;
  return f;
}

void SvgPlot::draw_axes(std::string& out, const Frame& f) const {
  out += "<rect x=\"" + px(f.left) + "\" y=\"" + px(f.top) + "\" width=\"" + px(f.width) + "\" height=\"" +
         px(f.height) + "\" fill=\"#fff\" stroke=\"#888\"/>\n";
  const std::vector<double> xt = nice_ticks(f.x0, f.x1, 8), yt = nice_ticks(f.y0, f.y1, 6);
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  out += "<g class=\"grid\" stroke=\"#e4e4e4\" stroke-width=\"1\">";
  for (double t : xt)
    out += "<line x1=\"" + px(f.px_x(t)) + "\" y1=\"" + px(f.top) + "\" x2=\"" + px(f.px_x(t)) + "\" y2=\"" +
           px(f.top + f.height) + "\"/>";
  for (double t : yt)
    out += "<line x1=\"" + px(f.left) + "\" y1=\"" + px(f.px_y(t)) + "\" x2=\"" + px(f.left + f.width) +
           "\" y2=\"" + px(f.px_y(t)) + "\"/>";
  out += "</g>\n<g class=\"ticks\" font-size=\"11\" fill=\"#333\">";
  for (double t : xt)
    out += "<text x=\"" + px(f.px_x(t)) + "\" y=\"" + px(f.top + f.height + 14) + "\" text-anchor=\"middle\">" +
           tick_text(t, xstep) + "</text>";
  for (double t : yt)
    out += "<text x=\"" + px(f.left - 5) + "\" y=\"" + px(f.px_y(t) + 4) + "\" text-anchor=\"end\">" +
           tick_text(t, ystep) + "</text>";
  out += "</g>\n<text x=\"" + px(f.left + f.width / 2) + "\" y=\"" + px(height_px_ - 6) +
         "\" text-anchor=\"middle\" font-size=\"12\">" + xml_escape(x_label_) + "</text>\n";
  out += "<text transform=\"translate(14," + px(f.top + f.height / 2) +
         ") rotate(-90)\" text-anchor=\"middle\" font-size=\"12\">" + xml_escape(y_label_) + "</text>\n";
}

void SvgPlot::draw_series(std::string& out, const Frame& f, const Series& s, std::size_t budget) const {
  const std::size_t n = std::min(s.x.size(), s.y.size());
  std::vector<double> y(s.y.begin(), s.y.begin() + static_cast<std::ptrdiff_t>(n));
  auto ok = [&](std::size_t i) { return std::isfinite(s.x[i]) && std::isfinite(s.y[i]); };
  if (s.kind == Series::Kind::kMarkers) {
    // Markers are not decimated by value: every n-th one (they are few: rejections, parked periods).
    const std::size_t stride = std::max<std::size_t>(1, (n + budget - 1) / std::max<std::size_t>(1, budget));
    out += "<g class=\"markers\" fill=\"" + s.color + "\" stroke=\"" + s.color + "\">";
    for (std::size_t i = 0; i < n; i += stride) {
      if (!ok(i)) continue;
      const std::string cx = px(f.px_x(s.x[i])), cy = px(f.px_y(s.y[i]));
      const double r = s.size_px;
      std::string tip = i < s.tooltips.size() && !s.tooltips[i].empty()
                            ? "<title>" + xml_escape(s.tooltips[i]) + "</title>" : std::string();
      const double X = f.px_x(s.x[i]), Y = f.px_y(s.y[i]);
      if (s.shape == "cross") {
        out += "<path stroke-width=\"1.5\" d=\"";
        point(out, 'M', X - r, Y - r);
        point(out, 'L', X + r, Y + r);
        point(out, 'M', X - r, Y + r);
        point(out, 'L', X + r, Y - r);
        out += "\">";
        out += tip;
        out += "</path>";
      } else if (s.shape == "square")
        out += "<rect x=\"" + px(f.px_x(s.x[i]) - r) + "\" y=\"" + px(f.px_y(s.y[i]) - r) + "\" width=\"" +
               px(2 * r) + "\" height=\"" + px(2 * r) + "\">" + tip + "</rect>";
      else
        out += "<circle cx=\"" + cx + "\" cy=\"" + cy + "\" r=\"" + px(r) + "\">" + tip + "</circle>";
    }
    out += "</g>\n";
    return;
  }
  if (s.kind == Series::Kind::kBand) {
    // The band: upper edge forwards, lower edge back, one polygon per finite stretch.
    std::vector<std::size_t> idx = decimate_min_max(y, std::max<std::size_t>(4, budget / 2));
    out += "<path class=\"band\" fill=\"" + s.color + "\" fill-opacity=\"0.25\" stroke=\"none\" d=\"";
    std::size_t k = 0;
    while (k < idx.size()) {
      std::vector<std::size_t> run;
      for (; k < idx.size(); ++k) {
        const std::size_t i = idx[k];
        if (!ok(i) || i >= s.y2.size() || !std::isfinite(s.y2[i])) break;
        run.push_back(i);
      }
      ++k;
      if (run.size() < 2) continue;
      for (std::size_t j = 0; j < run.size(); ++j) point(out, j == 0 ? 'M' : 'L', f.px_x(s.x[run[j]]), f.px_y(s.y2[run[j]]));
      for (std::size_t j = run.size(); j-- > 0;) point(out, 'L', f.px_x(s.x[run[j]]), f.px_y(s.y[run[j]]));
      out += "Z";
    }
    out += "\"/>\n";
    return;
  }
  std::vector<std::size_t> idx = decimate_min_max(y, budget);
  out += "<path class=\"series\" fill=\"none\" stroke=\"" + s.color + "\" stroke-width=\"" + px(s.size_px) +
         "\" stroke-linejoin=\"round\" d=\"";
  bool pen_down = false;
  for (std::size_t i : idx) {
    if (!ok(i)) {
      pen_down = false;
      continue;
    }
    point(out, pen_down ? 'L' : 'M', f.px_x(s.x[i]), f.px_y(s.y[i]));
    pen_down = true;
  }
  out += "\"/>\n";
}

void SvgPlot::draw_legend(std::string& out) const {
  double x = width_px_ - kRightPx;
  out += "<g class=\"legend\" font-size=\"11\">";
  for (auto it = series_.rbegin(); it != series_.rend(); ++it) {
    if (it->label.empty()) continue;
    const double w = 7.0 * static_cast<double>(it->label.size()) + 18;
    x -= w;
    out += "<rect x=\"" + px(x) + "\" y=\"10\" width=\"10\" height=\"10\" fill=\"" + it->color +
           "\"" + (it->kind == Series::Kind::kBand ? " fill-opacity=\"0.25\"" : "") + "/><text x=\"" +
           px(x + 13) + "\" y=\"19\">" + xml_escape(it->label) + "</text>";
  }
  out += "</g>\n";
}

std::string SvgPlot::svg() const {
  const Frame f = frame();
  std::string out = "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" data-plot=\"" + xml_escape(id_) +
                    "\" width=\"" + px(width_px_) + "\" height=\"" + px(height_px_) + "\" viewBox=\"0 0 " +
                    px(width_px_) + " " + px(height_px_) + "\" font-family=\"sans-serif\">\n";
  out += "<text x=\"" + px(kLeftPx) + "\" y=\"19\" font-size=\"13\" font-weight=\"bold\">" + xml_escape(title_) +
         "</text>\n";
  draw_axes(out, f);
  // Each series' share of the plot's point budget, by its length.
  std::size_t total = 0;
  for (const Series& s : series_) total += s.x.size() * (s.kind == Series::Kind::kBand ? 2 : 1);
  out += "<g class=\"data\">\n";
  for (int pass = 0; pass < 3; ++pass)  // bands under lines under markers
    for (const Series& s : series_) {
      if (static_cast<int>(s.kind) != (pass == 0 ? 1 : pass == 1 ? 0 : 2)) continue;
      const double share = total ? static_cast<double>(s.x.size()) / static_cast<double>(total) : 1.0;
      draw_series(out, f, s, std::max<std::size_t>(8, static_cast<std::size_t>(share * kSvgMaxPointsPerPlot)));
    }
  for (const Label& l : labels_)
    out += "<text x=\"" + px(f.px_x(l.x) + 4) + "\" y=\"" + px(f.px_y(l.y) - 4) + "\" font-size=\"11\" fill=\"" +
           l.color + "\">" + xml_escape(l.text) + "</text>\n";
  out += "</g>\n";
  if (!note_.empty())
    out += "<text x=\"" + px(f.left + f.width / 2) + "\" y=\"" + px(f.top + f.height / 2) +
           "\" text-anchor=\"middle\" font-size=\"13\" fill=\"#a00\">" + xml_escape(note_) + "</text>\n";
  draw_legend(out);
  out += "</svg>\n";
  return out;
}

}  // namespace strapgrav
