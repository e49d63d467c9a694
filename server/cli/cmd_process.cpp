// `strapgrav process`: one flight's imu.csv and gnss.csv to gravity.csv,
// closure.json, lines.json and report.json, with a summary on stdout.
#include <chrono>
#include <iostream>
#include <optional>

#include "engine/calibration/calibration.hpp"
#include "engine/processing/process.hpp"
#include "engine/processing/process_outputs.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/progress_bar.hpp"

namespace strapgrav::cli {

void add_process(CLI::App& app, Registry& reg) {
  struct Opts {
    std::string imu, gnss, config, calibration, out;
    bool quiet = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand("process", "Process one flight: gravity.csv closure.json lines.json report.json");
  c->add_option("--imu", o->imu, "imu.csv")->required();
  c->add_option("--gnss", o->gnss, "gnss.csv")->required();
  c->add_option("--config", o->config, "processing config JSON (engine/processing_config.hpp)");
  c->add_option("--calibration", o->calibration, "calibration document (strapgrav calibrate)");
  c->add_option("--out", o->out, "output directory")->required();
  c->add_flag("--quiet", o->quiet, "no progress bar and no summary");
  reg.push_back({c, [o]() {
    const auto t0 = std::chrono::steady_clock::now();
    const ProcessingConfig cfg = o->config.empty() ? default_processing_config() : read_processing_config(o->config);
    // The calibration is read before the (long) data so that a bad document fails at once.
    std::optional<CalibrationDocument> doc;
    if (!o->calibration.empty()) doc = read_calibration(o->calibration);
    const FlightData data = load_flight_data(o->imu, o->gnss);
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
    write_process_outputs(r, cfg, o->out, hook ? nlohmann::json{{"calibration", applied}} : nlohmann::json::object());
    if (!o->quiet) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (hook)
        std::cout << "calibration: " << applied["method"].get<std::string>() << " of IMU \""
                  << applied["imu_serial"].get<std::string>() << "\" (" << o->calibration << "), "
                  << applied["samples_corrected"].get<long>() << " samples corrected, "
                  << applied["samples_temperature_clamped"].get<long>() << " outside its temperature range\n";
      std::cout << process_summary(r, cfg) << "wrote " << o->out << "/{gravity.csv,closure.json,lines.json,report.json} in "
                << el << " s\n";
    }
    return 0;
  }});
}

}  // namespace strapgrav::cli
