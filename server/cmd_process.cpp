// `strapgrav process`: one flight's imu.csv and gnss.csv to gravity.csv,
// closure.json, lines.json and report.json, with a summary on stdout.
#include <chrono>
#include <iostream>

#include "engine/process.hpp"
#include "server/commands.hpp"
#include "server/progress.hpp"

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
    ImuCorrection correction;
    const FlightData data = load_flight_data(o->imu, o->gnss);
    ProgressBar bar("process", o->quiet);
    const ProcessResult r = process_flight(data, cfg, correction, [&](const std::string&, double f) { bar.update(f); });
    bar.done();
    write_process_outputs(r, cfg, o->out);
    if (!o->quiet) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::cout << process_summary(r, cfg) << "wrote " << o->out << "/{gravity.csv,closure.json,lines.json,report.json} in "
                << el << " s\n";
    }
    return 0;
  }});
}

}  // namespace strapgrav::cli
