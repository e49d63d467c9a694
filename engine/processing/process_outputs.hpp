/**
 * @file process_outputs.hpp
 * @brief What a processing run leaves behind: the output directory
 *        (gravity.csv, closure.json, lines.json, report.json, product.json), the report
 *        and the human summary of `strapgrav process`.
 */
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/processing/process.hpp"
#include "engine/processing/processing_config.hpp"

namespace strapgrav {

/// Writes gravity.csv, closure.json, lines.json, report.json and
/// product.json (product_metadata_of_run.hpp) into dir; report_extra: keys
/// added to report.json (e.g. the calibration applied; its "software" and
/// "inputs" also go into product.json); with_report_html: also the quality
/// report, report.html (report_html.hpp; `process --report`; also when the
/// config's output.report_html says so).
void write_process_outputs(const ProcessResult& r, const ProcessingConfig& config,
                           const std::string& dir, const nlohmann::json& report_extra = nlohmann::json::object(),
                           bool with_report_html = false);

/// The run's report (what report.json holds).
[[nodiscard]] nlohmann::json process_report(const ProcessResult& r, const ProcessingConfig& config);

/// closure.json: the closure with its own warnings ("warnings": the closure test's).
[[nodiscard]] nlohmann::json closure_json(const ProcessResult& r);

/// The run's warnings, one "warning: … [code]" line each (stderr of `strapgrav process`).
[[nodiscard]] std::string process_warnings_text(const ProcessResult& r);

/// A human summary of the run (stdout of `strapgrav process`).
[[nodiscard]] std::string process_summary(const ProcessResult& r, const ProcessingConfig& config);

}  // namespace strapgrav
