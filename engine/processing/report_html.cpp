#include "engine/processing/report_html.hpp"

#include <cmath>
#include <cstdio>

#include "engine/formats/svg_plot.hpp"

namespace strapgrav {

namespace {

/// A number with `decimals` decimals; "–" when not finite.
std::string num(double v, int decimals) {
  if (!std::isfinite(v)) return "–";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

/// A JSON value as table text (strings unquoted).
std::string text_of(const nlohmann::json& j) {
  if (j.is_string()) return j.get<std::string>();
  if (j.is_null()) return "–";
  return j.dump();
}

std::string row(const std::string& key, const std::string& value_html) {
  return "<tr><th>" + xml_escape(key) + "</th><td>" + value_html + "</td></tr>\n";
}

/// The header: flight, software, run, inputs with their SHA-256, warnings.
std::string header_section(const ProcessResult& r, const nlohmann::json& report) {
  std::string flight = report.contains("flight") ? text_of(report.at("flight")) : std::string();
  std::string out = "<section id=\"summary\"><h2>Run</h2><table class=\"kv\">\n";
  if (!flight.empty()) out += row("flight", xml_escape(flight));
  if (report.contains("software") && report.at("software").is_object())
    out += row("software", xml_escape(report["software"].value("name", "") + " " +
                                      report["software"].value("version", "")));
  out += row("processed", num((r.end_s - r.start_s) / 3600.0, 2) + " h, GPS " + num(r.start_s, 1) + " … " +
                              num(r.end_s, 1) + " s");
  out += row("IMU", std::to_string(r.imu_samples) + " samples at " + num(r.imu_rate_hz, 0) + " Hz");
  std::size_t position_rejected = 0;
  for (const InnovationRecord& x : r.innovations) position_rejected += x.accepted ? 0 : 1;
  out += row("GNSS", std::to_string(r.gnss_fixes) + " fixes; " + std::to_string(r.statistics.position_updates) +
                         " position updates accepted, " + std::to_string(position_rejected) +
                         " rejected; " + std::to_string(r.statistics.rejected) +
                         " updates of all kinds (position, velocity, zero velocity) rejected by the gate");
  out += row("alignment", xml_escape(r.alignment));
  out += row("lines", "<span id=\"line-count\">" + std::to_string(r.products.lines.size()) + "</span>");
  out += "</table>\n";
  if (report.contains("inputs") && report.at("inputs").is_array() && !report.at("inputs").empty()) {
    out += "<h3>Inputs</h3><table><tr><th>role</th><th>file</th><th>format</th><th>SHA-256</th></tr>\n";
    for (const auto& in : report.at("inputs"))
      out += "<tr><td>" + xml_escape(text_of(in.value("role", nlohmann::json()))) + "</td><td>" +
             xml_escape(text_of(in.value("file", nlohmann::json()))) + "</td><td>" +
             xml_escape(text_of(in.value("format", nlohmann::json()))) + "</td><td class=\"hash\">" +
             xml_escape(text_of(in.value("sha256", nlohmann::json()))) + "</td></tr>\n";
    out += "</table>\n";
  }
  out += "<h3>Warnings</h3>";
  const nlohmann::json warnings = report.value("warnings", nlohmann::json::array());
  if (!warnings.is_array() || warnings.empty()) {
    out += "<p id=\"warnings\">none</p>\n";
  } else {
    out += "<ul id=\"warnings\" class=\"warn\">";
    for (const auto& w : warnings)
      out += "<li>" + xml_escape(text_of(w.value("message", nlohmann::json()))) + " <code>[" +
             xml_escape(text_of(w.value("code", nlohmann::json()))) + "]</code></li>";
    out += "</ul>\n";
  }
  return out + "</section>\n";
}

/// Parked periods and the closure (closure.json's numbers).
std::string parked_section(const ProcessResult& r, const std::vector<std::string>& plots) {
  const Closure& c = r.products.closure;
  std::string out = "<section id=\"parked\"><h2>Parked periods and closure</h2>\n<table class=\"kv\">\n";
  if (c.valid) {
    out += row("closure", "<span id=\"closure-mgal\">" + num(c.closure_mgal, 3) + "</span> mGal" +
                              (c.relative ? " (relative: " + xml_escape(c.note) + ")" : std::string()));
    out += row("drift", "<span id=\"drift-mgal-per-h\">" + num(c.drift_mgal_per_h, 3) + "</span> mGal/h over " +
                            num(c.duration_h, 2) + " h");
    for (const auto& [name, s] : {std::pair<const char*, const StaticEstimate*>{"pre-flight", &c.pre},
                                  {"post-flight", &c.post}})
      out += row(name, "GPS " + num(s->t0_s, 0) + " … " + num(s->t1_s, 0) + " s: estimate " +
                           num(s->estimate_mgal, 3) + " mGal, reference " + num(s->reference_mgal, 3) +
                           " mGal, δg " + num(s->dgd_mgal, 3) + " mGal");
  } else {
    out += row("closure", "<span id=\"closure-mgal\">not available</span> (" + xml_escape(c.note) + ")");
  }
  out += row("sensor temperature", num(c.sensor_temp_min_c, 2) + " … " + num(c.sensor_temp_max_c, 2) + " °C");
  out += "</table>\n";
  for (std::size_t k = 0; k < plots.size(); ++k)
    out += "<figure>" + plots[k] + "<figcaption>P" + std::to_string(k + 1) + ": GPS " + num(r.statics[k].t0_s, 0) +
           " … " + num(r.statics[k].t1_s, 0) + " s (" + num((r.statics[k].t1_s - r.statics[k].t0_s) / 60.0, 1) +
           " min)</figcaption></figure>\n";
  return out + "</section>\n";
}

/// One figure per line with its lines.json statistics.
std::string lines_section(const ProcessResult& r, const std::vector<std::string>& plots) {
  std::string out = "<section id=\"lines\"><h2>δg down per line</h2>\n";
  if (plots.empty()) out += "<p>no lines found</p>\n";
  for (std::size_t k = 0; k < plots.size(); ++k) {
    const LineSummary& l = r.products.lines[k];
    out += "<figure>" + plots[k] + "<figcaption>" + xml_escape(l.id) + " (" + xml_escape(l.source) + "): " +
           num(l.length_km, 1) + " km, heading " + num(l.heading_deg, 1) + "°, h " + num(l.mean_h_m, 0) +
           " m; δg down mean " + num(l.mean_mgal.z(), 2) + " mGal, RMS " + num(l.rms_mgal.z(), 2) +
           " mGal, mean σ " + num(l.mean_sigma_mgal.z(), 2) + " mGal" +
           (l.coverage >= 0 ? ", coverage " + num(100 * l.coverage, 0) + " %" : std::string()) +
           "</figcaption></figure>\n";
  }
  return out + "</section>\n";
}

const char* kStyle =
    "body{font-family:sans-serif;margin:1.5em;color:#222;max-width:800px}"
    "table{border-collapse:collapse;margin:.5em 0}th,td{border:1px solid #ccc;padding:2px 6px;"
    "text-align:left;font-size:13px}td.hash{font-family:monospace;font-size:11px}"
    "figure{margin:.8em 0}figcaption{font-size:12px;color:#444}.warn li{color:#a00}"
    "h2{border-bottom:1px solid #ccc;margin-top:1.5em}";

}  // namespace

std::string report_html(const ProcessResult& r, const nlohmann::json& report) {
  const ReportPlots plots = report_plots(r);
  const std::string flight = report.contains("flight") ? text_of(report.at("flight")) : std::string("flight");
  std::string out =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
      // Nothing may be fetched: no script, images, fonts or connections;
      // only the inline style sheet and the inline SVG.
      "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src 'unsafe-inline'\">\n"
      "<title>strapgrav quality report: " + xml_escape(flight) + "</title>\n<style>" + kStyle +
      "</style></head>\n<body>\n<h1>Quality report: " + xml_escape(flight) + "</h1>\n";
  out += header_section(r, report);
  out += "<section id=\"track\"><h2>Track</h2><figure>" + plots.track +
         "<figcaption>Lines coloured and labelled by id at their start; squares: parked positions."
         "</figcaption></figure></section>\n";
  out += "<section id=\"flight\"><h2>Height, speed and temperature</h2>" + plots.height + plots.speed +
         plots.temperature + "</section>\n";
  out += lines_section(r, plots.lines);
  out += "<section id=\"gnss\"><h2>GNSS innovations</h2>" + plots.innovations + "</section>\n";
  out += parked_section(r, plots.parked);
  out += "</body></html>\n";
  return out;
}

}  // namespace strapgrav
