// The plots of report.html (report_html.hpp), each drawn from the run's
// smoothed epochs, product rows, lines, parked periods and GNSS innovations.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "engine/core/units.hpp"
#include "engine/formats/svg_plot.hpp"
#include "engine/processing/report_html.hpp"

namespace strapgrav {

namespace {

/// Colours of the lines on the map and their plots (cycled).
const char* line_colour(std::size_t i) {
  static const char* const c[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                                  "#17becf", "#8c564b", "#e377c2", "#bcbd22", "#7f7f7f"};
  return c[i % (sizeof c / sizeof c[0])];
}

/// Every k-th index so that at most max_points remain (for the track, where a
/// min/max by value would zigzag a path that is drawn in two coordinates).
std::vector<std::size_t> stride_indices(std::size_t n, std::size_t max_points) {
  const std::size_t k = std::max<std::size_t>(1, (n + max_points - 1) / std::max<std::size_t>(1, max_points));
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < n; i += k) idx.push_back(i);
  if (n > 0 && idx.back() != n - 1) idx.push_back(n - 1);
  return idx;
}

/// Hours since the start of the run.
double hours(const ProcessResult& r, double t_s) { return (t_s - r.start_s) / 3600.0; }

/// Mean position of the epochs in a parked period (NaN when none).
std::pair<double, double> parked_position_deg(const ProcessResult& r, const TimeInterval& p) {
  double lat = 0, lon = 0;
  std::size_t n = 0;
  for (const SmoothedEpoch& e : r.epochs)
    if (e.nav.time_s >= p.t0_s && e.nav.time_s <= p.t1_s) lat += e.nav.lat_rad, lon += e.nav.lon_rad, ++n;
  if (n == 0) return {kNaN, kNaN};
  return {lat / static_cast<double>(n) / kDeg_rad, lon / static_cast<double>(n) / kDeg_rad};
}

std::string track_plot(const ProcessResult& r) {
  SvgPlot p("track", "Track", "longitude, deg", "latitude, deg");
  p.set_size(760, 520);
  std::vector<double> lat, lon;
  for (std::size_t i : stride_indices(r.epochs.size(), 800)) {
    lat.push_back(r.epochs[i].nav.lat_rad / kDeg_rad);
    lon.push_back(r.epochs[i].nav.lon_rad / kDeg_rad);
  }
  double lat_mid = 0;
  for (double v : lat) lat_mid += v / static_cast<double>(std::max<std::size_t>(1, lat.size()));
  // Equirectangular with the cos(lat) aspect: a degree of longitude is drawn
  // cos(lat) times as long as one of latitude (Snyder, Map Projections 1987, §12).
  p.set_aspect(std::cos(lat_mid * kDeg_rad));
  p.line("track", "#999", lon, lat, 1.0);
  const std::size_t per_line =
      r.products.lines.empty() ? 0 : 1000 / r.products.lines.size();
  for (std::size_t k = 0; k < r.products.lines.size(); ++k) {
    const LineSummary& l = r.products.lines[k];
    std::vector<std::size_t> on;
    for (std::size_t i = 0; i < r.products.rows.size(); ++i)
      if (r.products.rows[i].line == l.id) on.push_back(i);
    std::vector<double> la, lo;
    for (std::size_t j : stride_indices(on.size(), per_line)) {
      la.push_back(r.products.rows[on[j]].lat_deg);
      lo.push_back(r.products.rows[on[j]].lon_deg);
    }
    p.line("", line_colour(k), lo, la, 2.5);
    p.label(l.lon0_deg, l.lat0_deg, l.id, line_colour(k));
  }
  std::vector<double> plat, plon;
  std::vector<std::string> tips;
  for (std::size_t k = 0; k < r.statics.size(); ++k) {
    const auto [a, o] = parked_position_deg(r, r.statics[k]);
    plat.push_back(a);
    plon.push_back(o);
    tips.push_back(std::string("parked period P").append(std::to_string(k + 1)));
  }
  p.markers("parked", "#000", "square", plon, plat, 5, tips);
  if (r.epochs.empty()) p.note("no epochs");
  return p.svg();
}

/// One quantity of the smoothed epochs against time (height, speed, temperature).
SvgPlot epoch_series_plot(const ProcessResult& r, const char* id, const char* title, const char* y_label,
                          const char* colour, const std::function<double(const SmoothedEpoch&)>& value) {
  SvgPlot p(id, title, "time since start, h", y_label);
  p.set_size(760, 220);
  std::vector<double> t, y;
  for (const SmoothedEpoch& e : r.epochs) t.push_back(hours(r, e.nav.time_s)), y.push_back(value(e));
  p.line("", colour, t, y);
  return p;
}

std::string height_plot(const ProcessResult& r) {
  return epoch_series_plot(r, "height", "Height", "ellipsoidal height, m", "#1f77b4",
                           [](const SmoothedEpoch& e) { return e.nav.h_m; })
      .svg();
}

std::string speed_plot(const ProcessResult& r) {
  return epoch_series_plot(r, "speed", "Ground speed", "speed, m/s", "#2ca02c",
                           [](const SmoothedEpoch& e) { return e.nav.vel_ned_mps.head<2>().norm(); })
      .svg();
}

std::string temperature_plot(const ProcessResult& r) {
  SvgPlot p = epoch_series_plot(r, "temperature", "Sensor temperature", "temperature, °C", "#d62728",
                                [](const SmoothedEpoch& e) { return e.temp_c; });
  const bool any = std::any_of(r.epochs.begin(), r.epochs.end(),
                               [](const SmoothedEpoch& e) { return std::isfinite(e.temp_c); });
  if (!any) p.note("no sensor temperature in the IMU data");
  return p.svg();
}

std::string innovations_plot(const ProcessResult& r) {
  SvgPlot p("innovations", "GNSS position innovations", "time since start, h", "|innovation|, m");
  p.set_size(760, 240);
  std::vector<double> t, n, rt, rn;
  std::vector<std::string> tips;
  for (const InnovationRecord& x : r.innovations) {
    if (x.accepted) {
      t.push_back(hours(r, x.time_s)), n.push_back(x.norm_m);
      continue;
    }
    rt.push_back(hours(r, x.time_s)), rn.push_back(x.norm_m);
    char buf[96];
    std::snprintf(buf, sizeof buf, "rejected at %.1f s: |nu| %.3g m, chi2 %.3g", x.time_s, x.norm_m, x.chi2);
    tips.emplace_back(buf);
  }
  p.line("accepted", "#1f77b4", t, n, 1.0);
  p.markers(std::string("rejected (").append(std::to_string(rt.size())).append(")"), "#d62728", "cross", rt, rn, 4,
            tips);
  if (r.innovations.empty()) p.note("no GNSS position updates");
  return p.svg();
}

/// Along-track distance of each row from the first, km (equirectangular
/// steps on the mean radius: a plot axis, not a survey figure).
std::vector<double> along_track_km(const std::vector<const ProductRow*>& rows) {
  constexpr double kEarthRadius_km = 6371.0;
  std::vector<double> d;
  double s = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (i > 0) {
      const double dlat = (rows[i]->lat_deg - rows[i - 1]->lat_deg) * kDeg_rad;
      const double dlon = (rows[i]->lon_deg - rows[i - 1]->lon_deg) * kDeg_rad * std::cos(rows[i]->lat_deg * kDeg_rad);
      s += kEarthRadius_km * std::hypot(dlat, dlon);
    }
    d.push_back(s);
  }
  return d;
}

std::string line_plot(const ProcessResult& r, std::size_t k) {
  const LineSummary& l = r.products.lines[k];
  std::vector<const ProductRow*> rows;
  for (const ProductRow& row : r.products.rows)
    if (row.line == l.id) rows.push_back(&row);
  SvgPlot p(std::string("line-").append(l.id), std::string("Line ").append(l.id), "along track, km",
            "δg down, mGal");
  p.set_size(760, 220);
  std::vector<double> g, lo, hi;
  for (const ProductRow* row : rows) {
    g.push_back(row->dg_mgal.z());
    lo.push_back(row->dg_mgal.z() - row->sdg_mgal.z());
    hi.push_back(row->dg_mgal.z() + row->sdg_mgal.z());
  }
  const std::vector<double> x = along_track_km(rows);
  p.band("±1σ", line_colour(k), x, lo, hi);
  p.line("δg down", line_colour(k), x, g);
  if (rows.empty()) p.note("no product rows on this line");
  return p.svg();
}

std::string parked_plot(const ProcessResult& r, std::size_t k) {
  const TimeInterval& period = r.statics[k];
  SvgPlot p(std::string("parked-").append(std::to_string(k + 1)),
            std::string("Parked period P").append(std::to_string(k + 1)), "time since the period began, min",
            "smoothed δg down, mGal");
  p.set_size(760, 200);
  std::vector<double> t, g, lo, hi;
  double sum = 0;
  for (const SmoothedEpoch& e : r.epochs) {
    if (e.nav.time_s < period.t0_s || e.nav.time_s > period.t1_s) continue;
    t.push_back((e.nav.time_s - period.t0_s) / 60.0);
    g.push_back(e.dg_mps2.z() / kMgal_mps2);
    lo.push_back(g.back() - e.sdg_mps2.z() / kMgal_mps2);
    hi.push_back(g.back() + e.sdg_mps2.z() / kMgal_mps2);
    sum += g.back();
  }
  p.band("±1σ", "#9467bd", t, lo, hi);
  p.line("δg down", "#9467bd", t, g);
  if (!t.empty()) {
    // The static estimate: the mean over the period, as the closure takes it (closure.hpp).
    const double mean = sum / static_cast<double>(t.size());
    p.line("estimate", "#000", {t.front(), t.back()}, {mean, mean}, 1.0);
  } else {
    p.note("no epochs in this period");
  }
  return p.svg();
}

}  // namespace

const std::vector<std::string>& report_plot_names() {
  static const std::vector<std::string> names = {"track", "height", "speed", "temperature", "innovations"};
  return names;
}

ReportPlots report_plots(const ProcessResult& r) {
  ReportPlots p;
  p.track = track_plot(r);
  p.height = height_plot(r);
  p.speed = speed_plot(r);
  p.temperature = temperature_plot(r);
  p.innovations = innovations_plot(r);
  for (std::size_t k = 0; k < r.products.lines.size(); ++k) p.lines.push_back(line_plot(r, k));
  for (std::size_t k = 0; k < r.statics.size(); ++k) p.parked.push_back(parked_plot(r, k));
  return p;
}

}  // namespace strapgrav
