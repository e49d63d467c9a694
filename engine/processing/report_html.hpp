/**
 * @file report_html.hpp
 * @brief The per-flight quality report, report.html (`strapgrav process
 *        --report`, GET /v1/flights/{fid}/report): one self-contained HTML
 *        page with inline SVG plots (svg_plot.hpp) of the run: the track
 *        map with the lines and parked positions, height and speed,
 *        sensor temperature, δg down per line with its σ band and the
 *        lines.json statistics, the GNSS position innovations with the
 *        rejected fixes marked, the parked periods with their static
 *        estimates and the closure; a header table with the software, the
 *        inputs' SHA-256 and the warnings of report.json.
 *
 * No script, no external font, style sheet or image: the page carries a
 * Content-Security-Policy of `default-src 'none'; style-src 'unsafe-inline'`
 * so a browser fetches nothing. Each plot is an <svg class="plot"
 * data-plot="NAME"> with NAME one of report_plot_names() or "line-ID".
 */
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/processing/process.hpp"

namespace strapgrav {

/// The names (data-plot) of the plots every report has, besides one "line-ID" per line
/// and one "parked-N" (1-based) per parked period.
[[nodiscard]] const std::vector<std::string>& report_plot_names();

/**
 * @brief The report page.
 * @param r      the run
 * @param report report.json as written (process_report with the caller's
 *               extra keys: "software", "inputs", optional "flight" name)
 */
[[nodiscard]] std::string report_html(const ProcessResult& r, const nlohmann::json& report);

/// The plots of the run (report_plots.cpp), each an <svg> element, in page order.
struct ReportPlots {
  std::string track, height, speed, temperature, innovations;  ///< one each
  std::vector<std::string> lines;   ///< one per line of r.products.lines, same order
  std::vector<std::string> parked;  ///< one per parked period of r.statics, same order
};

/// Draws the plots of report.html from the run.
[[nodiscard]] ReportPlots report_plots(const ProcessResult& r);

}  // namespace strapgrav
