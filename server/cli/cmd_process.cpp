// `strapgrav process`: one flight's IMU and GNSS files to gravity.csv,
// closure.json, lines.json, report.json (with the software version and
// the SHA-256 of every input) and product.json, with a summary on stdout.
#include <chrono>
#include <fstream>
#include <future>
#include <iostream>
#include <optional>

#include "api/crypto.hpp"
#include "engine/calibration/calibration.hpp"
#include "engine/core/error.hpp"
#include "engine/formats/series_files.hpp"
#include "engine/processing/cross_coupling_variance.hpp"
#include "engine/processing/process.hpp"
#include "engine/processing/process_outputs.hpp"
#include "engine/processing/processing_config_example.hpp"
#include "engine/processing/thermal_calibration_variance.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/progress_bar.hpp"

namespace strapgrav::cli {

namespace {

struct ProcessOpts {
  std::string imu, gnss, config, calibration, out;
  bool quiet = false, example_config = false, report_html = false;
};

/// SHA-256 of a file, read in 1-MiB blocks.
std::string file_sha256(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open");
  api::Sha256 h;
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    h.update(buf.data(), static_cast<std::size_t>(in.gcount()));
  }
  return h.hex();
}

/// report.json's record of what made the product: the software and version,
/// and every input file with its format and SHA-256 (DESIGN.md "Products").
nlohmann::json report_provenance(const ProcessOpts& o, const GnssCsvLayout& gnss_csv) {
  nlohmann::json inputs = nlohmann::json::array();
  auto add = [&](const char* role, const std::string& path, const std::string& format) {
    if (!path.empty()) inputs.push_back({{"role", role}, {"file", path}, {"format", format}, {"sha256", file_sha256(path)}});
  };
  add("imu", o.imu, to_string(imu_format_of_file(o.imu)));
  add("gnss", o.gnss, to_string(gnss_format_of_file(o.gnss, gnss_csv)));
  add("config", o.config, "json");
  add("calibration", o.calibration, "json");
  return {{"software", {{"name", "strapgrav"}, {"version", STRAPGRAV_VERSION}}}, {"inputs", inputs}};
}

}  // namespace

void add_process(CLI::App& app, Registry& reg) {
  using Opts = ProcessOpts;
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand("process", "Process one flight: gravity.csv closure.json lines.json report.json product.json");
  c->add_option("--imu", o->imu, "IMU file: imu.csv, Waypoint IMR or SGB (found by its content); required");
  c->add_option("--gnss", o->gnss,
                "GNSS file: gnss.csv, RTKLIB .pos, or a CSV export with other column names mapped by the "
                "config's gnss.columns (found by its content); required");
  c->add_option("--config", o->config,
                "processing config JSON (default: the defaults; see --example-config). IMU and GNSS more than "
                "0.5 s apart in time are refused with the estimated offset; gnss.time_offset_s (added to the GNSS "
                "times) applies a known one, e.g. +18 for a GNSS file in UTC");
  c->add_option("--calibration", o->calibration, "calibration document (strapgrav calibrate; default: none)");
  c->add_option("--out", o->out, "output directory; required");
  c->add_flag("--quiet", o->quiet, "no progress bar and no summary");
  c->add_flag("--report", o->report_html,
              "also write report.html: the flight's quality report (one self-contained page with SVG plots: "
              "track, height, speed, temperature, dgd per line with its sigma, GNSS innovations, parked periods)");
  c->add_flag("--example-config", o->example_config,
              "print a complete, commented processing config (every key, its default and unit) and exit");
  reg.push_back({c, [o]() {
    if (o->example_config) {
      std::cout << processing_config_example_text();
      return 0;
    }
    using Required = std::pair<const char*, const std::string*>;
    for (const auto& [flag, value] : {Required{"--imu", &o->imu}, Required{"--gnss", &o->gnss}, Required{"--out", &o->out}})
      if (value->empty()) throw InputError(std::string("process: ") + flag + " is required (or --example-config)");
    const auto t0 = std::chrono::steady_clock::now();
    ProcessingConfig cfg = o->config.empty() ? default_processing_config() : read_processing_config(o->config);
    // The calibration is read before the (long) data so that a bad document fails at once.
    std::optional<CalibrationDocument> doc;
    if (!o->calibration.empty()) doc = read_calibration(o->calibration);
    // What the σ carries of the thermal drift depends on whether the
    // calibration removes it: the thermal document's own uncertainty of the
    // z bias curve (thermal_calibration_variance.hpp), else a fraction of the
    // profile's drift (processing_config.hpp, accel_thermal_residual).
    if (doc) resolve_thermal_calibration(cfg.imu, thermal_calibration_uncertainty(*doc));
    resolve_thermal_residual(cfg.imu, doc && (doc->method == CalibrationMethod::Thermal ||
                                              doc->method == CalibrationMethod::Lut));
    // And what it carries of the z accelerometer's cross-coupling: the
    // calibration's σ when it estimates it, else the class figure.
    resolve_cross_coupling_sigma(cfg.imu, doc ? calibration_cross_coupling_sigma_rad(*doc) : kNaN);
    // The inputs' SHA-256 (a pass over every file) is computed beside the
    // processing, on another core when there is one.
    auto provenance = std::async(std::launch::async, [&o, &cfg] { return report_provenance(*o, cfg.gnss_csv); });
    const FlightData data = load_flight_data(o->imu, o->gnss, gnss_input_options(cfg));
    std::optional<CalibrationHook> hook;
    ImuCorrection correction;
    if (doc) {
      hook = make_calibration_hook(std::move(*doc), data.imu_dt_s);
      correction = hook->correct;
    }
    ProgressBar bar("process", o->quiet);
    const ProcessResult r = process_flight(data, cfg, correction, [&](const std::string& stage, double f) { bar.update(f, stage); });
    bar.done();
    // report.json records the calibration applied (process_report knows
    // nothing of calibrations).
    nlohmann::json applied;
    if (hook) {
      applied = calibration_summary(*hook);
      applied["file"] = o->calibration;
    }
    nlohmann::json extra = provenance.get();
    if (hook) extra["calibration"] = applied;
    write_process_outputs(r, cfg, o->out, extra, o->report_html);
    // Warnings go to stderr even with --quiet (and into report.json and
    // closure.json, which is how the service's job result carries them).
    std::cerr << process_warnings_text(r);
    if (!o->quiet) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (hook)
        std::cout << "calibration: " << applied["method"].get<std::string>() << " of IMU \""
                  << applied["imu_serial"].get<std::string>() << "\" (" << o->calibration << "), "
                  << applied["samples_corrected"].get<long>() << " samples corrected, "
                  << applied["samples_temperature_clamped"].get<long>() << " outside its temperature range\n";
      std::cout << process_summary(r, cfg) << "wrote " << o->out << "/{gravity.csv,closure.json,lines.json,report.json,product.json"
                << (o->report_html ? ",report.html" : "") << "} in "
                << el << " s\n";
    }
    return 0;
  }});
}

}  // namespace strapgrav::cli
