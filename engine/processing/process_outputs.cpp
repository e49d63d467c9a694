#include "engine/processing/process_outputs.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <system_error>

#include "engine/core/error.hpp"
#include "engine/formats/atomic_file.hpp"
#include "engine/formats/csv.hpp"
#include "engine/formats/gravity_csv.hpp"
#include "engine/processing/closure.hpp"
#include "engine/processing/line_summary.hpp"
#include "engine/processing/product_metadata_of_run.hpp"
#include "engine/processing/report_html.hpp"

namespace strapgrav {

namespace {

/// report.json "line_plan": null without a plan.
nlohmann::json line_plan_report(const LinePlanOutcome& p) {
  if (!p.used) return nullptr;
  return {{"path", p.path}, {"form", p.form}, {"planned", p.planned}, {"not_flown", p.not_flown}};
}

}  // namespace

nlohmann::json closure_json(const ProcessResult& r) {
  nlohmann::json j = to_json(r.products.closure);
  std::vector<ProductWarning> own;
  for (const ProductWarning& w : r.warnings)
    if (w.code == "closure_exceeds_sigma") own.push_back(w);
  j["warnings"] = to_json(own);
  return j;
}

nlohmann::json process_report(const ProcessResult& r, const ProcessingConfig& config) {
  const auto& st = r.statistics;
  nlohmann::json rejected = nlohmann::json::array();
  for (const auto& x : r.rejected)
    rejected.push_back({{"time_s", x.time_s}, {"kind", static_cast<int>(x.kind)}, {"chi2", x.chi2},
                        {"innovation", {x.innovation.x(), x.innovation.y(), x.innovation.z()}}});
  nlohmann::json statics = nlohmann::json::array();
  for (const auto& s : r.statics) statics.push_back({{"t_start_s", s.t0_s}, {"t_end_s", s.t1_s}});
  // The IMU/GNSS time offset: estimated_s on the data as processed (null
  // when not determinable, with the reason), applied_s = gnss.time_offset_s.
  const TimeOffsetEstimate& to = r.time_offset;
  auto number_or_null = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  nlohmann::json time_offset{{"estimated_s", number_or_null(to.offset_s)},
                             {"applied_s", r.time_offset_applied_s},
                             {"peak_correlation", number_or_null(to.peak_correlation)},
                             {"determinable", to.determinable}};
  if (!to.note.empty()) time_offset["note"] = to.note;
  nlohmann::json rtm = r.rtm.is_null() ? nlohmann::json{{"applied", false}} : r.rtm;
  return {{"rtm", rtm},
          {"config", to_json(config)},
          {"alignment", r.alignment},
          {"imu_rate_hz", r.imu_rate_hz},
          {"imu_samples", r.imu_samples},
          {"gnss_fixes", r.gnss_fixes},
          {"start_s", r.start_s},
          {"end_s", r.end_s},
          {"static_periods", statics},
          {"time_offset", time_offset},
          {"filter",
           {{"covariance_epochs", st.covariance_epochs}, {"position_updates", st.position_updates},
            {"velocity_updates", st.velocity_updates}, {"zupt_updates", st.zupt_updates},
            {"split_samples", st.split_samples}, {"rejected", st.rejected},
            {"stored_epochs", st.stored_epochs}, {"spilled_epochs", st.spilled_epochs}}},
          {"gate_recoveries", st.gate_recoveries},
          {"times_s",
           {{"alignment", r.times.alignment_s}, {"filter", r.times.filter_s},
            {"smoother", r.times.smoother_s}, {"products", r.times.products_s},
            {"time_offset", r.time_offset_cost_s}}},
          {"rejected_measurements", rejected},
          {"closure", closure_json(r)},
          {"warnings", to_json(r.warnings)},
          {"lines", to_json(r.products.lines)["lines"]},
          {"line_plan", line_plan_report(r.products.line_plan)}};
}

void write_process_outputs(const ProcessResult& r, const ProcessingConfig& config, const std::string& dir,
                           const nlohmann::json& report_extra, bool with_report_html) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create directory: " + ec.message());
  write_gravity_csv(r.products.rows, dir + "/gravity.csv");
  if (!r.rtm_mgal.empty()) {
    // rtm.csv: the RTM effect restored in gravity.csv, row by row (gravity.csv − rtm.csv = the reduced product).
    CsvWriter w(dir + "/rtm.csv", {"time_s", "lat_deg", "lon_deg", "h_m", "dgn_rtm_mgal", "dge_rtm_mgal", "dgd_rtm_mgal"});
    for (std::size_t i = 0; i < r.products.rows.size(); ++i) {
      const ProductRow& p = r.products.rows[i];
      w.num(p.time_s);
      w.fixed(p.lat_deg, 9);
      w.fixed(p.lon_deg, 9);
      w.fixed(p.h_m, 3);
      for (int k = 0; k < 3; ++k) w.fixed(r.rtm_mgal[i][k], 4);
      w.end_row();
    }
    w.close();
  }
  auto write_json = [&](const std::string& name, const nlohmann::json& j) {
    std::ofstream out(dir + "/" + name);
    out << j.dump(2) << "\n";
    if (!out) throw InputError(dir + "/" + name + ": write failed");
  };
  write_json("closure.json", closure_json(r));
  write_json("lines.json", to_json(r.products.lines, r.products.line_plan));
  nlohmann::json report = process_report(r, config);
  for (const auto& [key, value] : report_extra.items()) report[key] = value;
  write_json("report.json", report);
  // report.html is written whole or not at all (a reader never sees half a page).
  if (with_report_html || config.output_report_html) write_file_atomically(dir + "/report.html", report_html(r, report));
  // product.json: the product's metadata, with the report's software and
  // inputs (hashed once, by the caller).
  write_product_metadata(product_metadata_of_run(r, config, report), dir);
}

std::string process_summary(const ProcessResult& r, const ProcessingConfig& config) {
  std::ostringstream os;
  os << std::fixed;
  const auto& st = r.statistics;
  os << "processed " << std::setprecision(2) << (r.end_s - r.start_s) / 3600.0 << " h: " << r.imu_samples
     << " IMU samples at " << std::setprecision(0) << r.imu_rate_hz << " Hz, " << r.gnss_fixes
     << " GNSS fixes\n";
  os << "alignment: " << r.alignment << "\n";
  os << "IMU/GNSS time offset: " << std::setprecision(2);
  if (r.time_offset.determinable)
    os << r.time_offset.offset_s << " s (peak correlation " << r.time_offset.peak_correlation << ")";
  else
    os << (config.gnss_time_offset_check ? "not determinable (" + r.time_offset.note + ")" : r.time_offset.note);
  if (r.time_offset_applied_s != 0.0) os << "; gnss.time_offset_s " << r.time_offset_applied_s << " s applied";
  os << "\n";
  os << "updates: " << st.position_updates << " position, " << st.velocity_updates << " velocity, "
     << st.zupt_updates << " zero-velocity; " << st.rejected << " rejected by the gate\n";
  os << "time: filter " << std::setprecision(1) << r.times.filter_s << " s, smoother " << r.times.smoother_s
     << " s, products " << r.times.products_s << " s\n";
  os << "static periods: " << r.statics.size() << "; lines: " << r.products.lines.size()
     << "; filter length " << std::setprecision(0) << config.filter_length_s << " s\n";
  for (const auto& l : r.products.lines)
    os << "  " << std::left << std::setw(4) << l.id << std::right << std::setprecision(1) << std::setw(7)
       << l.length_km << " km  heading " << std::setw(5) << l.heading_deg << "  h " << std::setw(6)
       << l.mean_h_m << " m  dgd mean " << std::setprecision(2) << std::setw(8) << l.mean_mgal.z()
       << " rms " << std::setw(7) << l.rms_mgal.z() << "  sigma " << std::setw(5) << l.mean_sigma_mgal.z()
       << " mGal\n";
  for (const ProductWarning& w : r.warnings) os << "warning: " << w.message << " [" << w.code << "]\n";
  const Closure& c = r.products.closure;
  if (c.valid)
    os << "closure: " << std::setprecision(2) << c.closure_mgal << " mGal over " << c.duration_h
       << " h, drift " << std::setprecision(3) << c.drift_mgal_per_h << " mGal/h"
       << (c.relative ? " (" + c.note + ")" : std::string()) << "\n";
  else
    os << "closure: not available (" << c.note << ")\n";
  return os.str();
}

std::string process_warnings_text(const ProcessResult& r) {
  std::string s;
  for (const ProductWarning& w : r.warnings) s += "warning: " + w.message + " [" + w.code + "]\n";
  return s;
}

}  // namespace strapgrav
