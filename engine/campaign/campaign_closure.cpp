#include "engine/campaign/campaign_closure.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/formats/gps_time.hpp"
#include "engine/processing/process.hpp"

namespace strapgrav {

namespace {

double stat_or_nan(double x) { return std::isfinite(x) ? x : kNaN; }

nlohmann::json num(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

nlohmann::json to_json(const ColumnStatistics& s) {
  return {{"count", s.count}, {"mean", num(s.mean)}, {"min", num(s.min)},
          {"max", num(s.max)}, {"sigma", num(s.sigma)}, {"rms", num(s.rms)}};
}

std::string fmt(double x, int width, int decimals) {
  if (!std::isfinite(x)) return std::string(static_cast<std::size_t>(std::max(0, width - 1)), ' ') + "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%*.*f", width, decimals, x);
  return buf;
}

/// Hours as h:mm (rounded to the minute).
std::string hmm(double h, int width) {
  if (!std::isfinite(h)) return fmt(h, width, 0);
  const long minutes = std::lround(std::abs(h) * 60.0);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s%ld:%02ld", h < 0 ? "-" : "", minutes / 60, minutes % 60);
  std::string s = buf;
  if (static_cast<int>(s.size()) < width) s.insert(0, static_cast<std::size_t>(width) - s.size(), ' ');
  return s;
}

std::string pad_left(const std::string& s, int width) {
  return static_cast<int>(s.size()) >= width ? s : std::string(static_cast<std::size_t>(width) - s.size(), ' ') + s;
}

std::string pad_right(const std::string& s, int width) {
  return static_cast<int>(s.size()) >= width ? s : s + std::string(static_cast<std::size_t>(width) - s.size(), ' ');
}

}  // namespace

ColumnStatistics column_statistics(const std::vector<double>& values) {
  ColumnStatistics s;
  double sum = 0.0, sum2 = 0.0;
  for (double x : values) {
    if (!std::isfinite(x)) continue;
    ++s.count;
    sum += x;
    sum2 += x * x;
    s.min = s.count == 1 ? x : std::min(s.min, x);
    s.max = s.count == 1 ? x : std::max(s.max, x);
  }
  if (s.count == 0) return s;
  const double n = s.count;
  s.mean = sum / n;
  s.rms = std::sqrt(sum2 / n);
  if (s.count >= 2) {
    double ss = 0.0;  // two-pass for the σ (no cancellation)
    for (double x : values)
      if (std::isfinite(x)) ss += (x - s.mean) * (x - s.mean);
    s.sigma = std::sqrt(ss / (n - 1.0));
  }
  return s;
}

CampaignSummary summarize(const CampaignClosureTable& t) {
  CampaignSummary s;
  std::vector<double> tmin, tmax, dur;
  for (const CampaignFlightRow& r : t.flights) {
    tmin.push_back(stat_or_nan(r.temp_min_c));
    tmax.push_back(stat_or_nan(r.temp_max_c));
    dur.push_back(!r.cells.empty() && r.cells[0].valid ? r.duration_h : kNaN);
  }
  s.temp_min_c = column_statistics(tmin);
  s.temp_max_c = column_statistics(tmax);
  s.duration_h = column_statistics(dur);
  for (std::size_t v = 0; v < t.variants.size(); ++v) {
    std::vector<double> c, d;
    for (const CampaignFlightRow& r : t.flights) {
      const bool ok = v < r.cells.size() && r.cells[v].valid;
      c.push_back(ok ? r.cells[v].closure_mgal : kNaN);
      d.push_back(ok ? r.cells[v].drift_mgal_per_h : kNaN);
    }
    s.closure_mgal.push_back(column_statistics(c));
    s.drift_mgal_per_h.push_back(column_statistics(d));
  }
  return s;
}

std::string variant_name(const CalibrationDocument& d) {
  std::string n = to_string(d.method);
  // (append, not n += "-" + x: GCC 12 reports a false -Wrestrict there)
  if (d.method == CalibrationMethod::Thermal && d.thermal) n.append("-").append(d.thermal->model);
  if (d.method == CalibrationMethod::Lut && d.lut) n.append("-").append(to_string(d.lut->space));
  return n;
}

CampaignFlightRow campaign_row(const std::string& name, int day_of_year, const std::vector<Closure>& closures) {
  CampaignFlightRow r;
  r.name = name;
  r.day_of_year = day_of_year;
  if (!closures.empty()) {
    const Closure& c0 = closures.front();
    r.temp_min_c = c0.sensor_temp_min_c;
    r.temp_max_c = c0.sensor_temp_max_c;
    r.duration_h = c0.valid ? c0.duration_h : kNaN;
  }
  for (const Closure& c : closures) {
    ClosureCell cell;
    cell.valid = c.valid;
    cell.note = c.note;
    if (c.valid) {
      cell.closure_mgal = c.closure_mgal;
      cell.drift_mgal_per_h = c.drift_mgal_per_h;
    }
    r.cells.push_back(cell);
  }
  return r;
}

CampaignFlightRow process_campaign_flight(const std::string& name, const FlightData& data,
                                          const ProcessingConfig& config,
                                          const std::vector<CampaignVariant>& variants,
                                          const std::function<void(double)>& progress) {
  if (data.gnss.empty() || data.imu.empty()) throw InputError(name + ": no IMU or GNSS data");
  std::vector<Closure> closures;
  const double nv = static_cast<double>(std::max<std::size_t>(1, variants.size()));
  for (std::size_t v = 0; v < variants.size(); ++v) {
    const CampaignVariant& var = variants[v];
    ImuCorrection hook;
    if (var.calibration) hook = make_calibration_hook(*var.calibration, data.imu_dt_s).correct;
    const ProcessResult r = process_flight(data, config, hook, [&](const std::string&, double f) {
      if (progress) progress((static_cast<double>(v) + f) / nv);
    });
    closures.push_back(r.products.closure);
  }
  return campaign_row(name, gps_to_utc_date(data.gnss.front().time_s).day_of_year, closures);
}

std::string format_campaign_table(const CampaignClosureTable& t) {
  const std::size_t nv = t.variants.size();
  int name_w = 6;
  for (const CampaignFlightRow& r : t.flights) name_w = std::max(name_w, static_cast<int>(r.name.size()));
  std::vector<int> vw;  // width of each variant's columns
  for (const std::string& v : t.variants) vw.push_back(std::max(8, static_cast<int>(v.size()) + 1));
  const int doy_w = 5, temp_w = 7, dur_w = 9;
  std::ostringstream os;
  // Header: two lines, the column groups of the Chile table.
  std::string h1 = pad_right("flight", name_w) + pad_left("DOY", doy_w) + pad_left("T min", temp_w) +
                   pad_left("T max", temp_w) + pad_left("duration", dur_w);
  std::string h2 = pad_right("", name_w) + pad_left("", doy_w) + pad_left("degC", temp_w) + pad_left("degC", temp_w) +
                   pad_left("h:mm", dur_w);
  int cw = 0;
  for (int w : vw) cw += w;
  h1 += "  " + pad_right("closure [mGal]", cw) + "  " + "drift [mGal/h]";
  h2 += "  ";
  for (std::size_t v = 0; v < nv; ++v) h2 += pad_left(t.variants[v], vw[v]);
  h2 += "  ";
  for (std::size_t v = 0; v < nv; ++v) h2 += pad_left(t.variants[v], vw[v]);
  os << h1 << "\n" << h2 << "\n";
  const std::size_t rule = h2.size();
  os << std::string(rule, '-') << "\n";
  for (const CampaignFlightRow& r : t.flights) {
    os << pad_right(r.name, name_w) << pad_left(std::to_string(r.day_of_year), doy_w) << fmt(r.temp_min_c, temp_w, 1)
       << fmt(r.temp_max_c, temp_w, 1) << hmm(r.duration_h, dur_w) << "  ";
    for (std::size_t v = 0; v < nv; ++v)
      os << fmt(v < r.cells.size() && r.cells[v].valid ? r.cells[v].closure_mgal : kNaN, vw[v], 2);
    os << "  ";
    for (std::size_t v = 0; v < nv; ++v)
      os << fmt(v < r.cells.size() && r.cells[v].valid ? r.cells[v].drift_mgal_per_h : kNaN, vw[v], 3);
    os << "\n";
  }
  os << std::string(rule, '-') << "\n";
  const CampaignSummary s = summarize(t);
  struct Row {
    const char* name;
    double ColumnStatistics::* field;
  };
  const Row rows[] = {{"mean", &ColumnStatistics::mean}, {"min", &ColumnStatistics::min},
                      {"max", &ColumnStatistics::max},   {"sigma", &ColumnStatistics::sigma},
                      {"RMS", &ColumnStatistics::rms}};
  for (const Row& row : rows) {
    os << pad_right(row.name, name_w) << pad_left("", doy_w) << fmt(s.temp_min_c.*row.field, temp_w, 1)
       << fmt(s.temp_max_c.*row.field, temp_w, 1) << hmm(s.duration_h.*row.field, dur_w) << "  ";
    for (std::size_t v = 0; v < nv; ++v) os << fmt(s.closure_mgal[v].*row.field, vw[v], 2);
    os << "  ";
    for (std::size_t v = 0; v < nv; ++v) os << fmt(s.drift_mgal_per_h[v].*row.field, vw[v], 3);
    os << "\n";
  }
  int invalid = 0;
  for (const CampaignFlightRow& r : t.flights)
    for (std::size_t v = 0; v < r.cells.size(); ++v)
      if (!r.cells[v].valid) {
        if (invalid++ == 0) os << "no closure:\n";
        os << "  " << r.name << " (" << (v < nv ? t.variants[v] : "?") << "): " << r.cells[v].note << "\n";
      }
  os << s.closure_mgal.front().count << " of " << t.flights.size()
     << " flights with a closure; duration = time between the mid-times of the static periods; "
        "sigma with n - 1\n";
  return os.str();
}

nlohmann::json to_json(const CampaignClosureTable& t) {
  nlohmann::json flights = nlohmann::json::array();
  for (const CampaignFlightRow& r : t.flights) {
    nlohmann::json cells = nlohmann::json::array();
    for (std::size_t v = 0; v < r.cells.size(); ++v) {
      const ClosureCell& c = r.cells[v];
      nlohmann::json j = {{"variant", v < t.variants.size() ? t.variants[v] : std::string()},
                          {"valid", c.valid},
                          {"closure_mgal", num(c.closure_mgal)},
                          {"drift_mgal_per_h", num(c.drift_mgal_per_h)}};
      if (!c.valid) j["note"] = c.note;
      cells.push_back(j);
    }
    flights.push_back({{"name", r.name},
                       {"day_of_year", r.day_of_year},
                       {"sensor_temp_min_c", num(r.temp_min_c)},
                       {"sensor_temp_max_c", num(r.temp_max_c)},
                       {"duration_h", num(r.duration_h)},
                       {"closures", cells}});
  }
  const CampaignSummary s = summarize(t);
  nlohmann::json closure = nlohmann::json::object(), drift = nlohmann::json::object();
  for (std::size_t v = 0; v < t.variants.size(); ++v) {
    closure[t.variants[v]] = to_json(s.closure_mgal[v]);
    drift[t.variants[v]] = to_json(s.drift_mgal_per_h[v]);
  }
  return {{"variants", t.variants},
          {"flights", flights},
          {"summary",
           {{"sensor_temp_min_c", to_json(s.temp_min_c)},
            {"sensor_temp_max_c", to_json(s.temp_max_c)},
            {"duration_h", to_json(s.duration_h)},
            {"closure_mgal", closure},
            {"drift_mgal_per_h", drift}}}};
}

}  // namespace strapgrav
