// `strapgrav campaign`: the campaign closure table (METHODS.md, the Chile
// 2013 table): every flight processed without and with each calibration,
// one row per flight (day of year, sensor temperature min/max, duration,
// error of closure and drift per variant) and the mean/min/max/sigma/RMS rows.
//
// Each --flights DIR holds imu.csv and gnss.csv (what `strapgrav simulate`
// writes). The processing config of a flight: --config when given, with
// the flight's reference gravity from DIR/config.json when present
// (simulate writes one, with the reference gravity of the parking
// position); else DIR/config.json; else the defaults. The day
// of year is the UTC day of the first GNSS fix (GPS time minus the leap
// seconds): the date of the recording, not of a scenario file.
#include <chrono>
#include <filesystem>
#include <iostream>

#include "engine/campaign/campaign_closure.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/progress_bar.hpp"

namespace strapgrav::cli {

namespace {
namespace fs = std::filesystem;
}  // namespace

void add_campaign(CLI::App& app, Registry& reg) {
  struct Opts {
    std::vector<std::string> flights, calibrations;
    std::string config;
    bool json = false, quiet = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand(
      "campaign", "Campaign closure table: every flight without and with the calibrations (errors of closure, drift)");
  c->add_option("--flights", o->flights, "flight directories, each with imu.csv and gnss.csv [config.json]")
      ->required();
  c->add_option("--calibration", o->calibrations,
                "calibration document(s) (strapgrav calibrate); each adds a closure and a drift column");
  c->add_option("--config", o->config,
                "processing config JSON for every flight (the reference gravity still from DIR/config.json)");
  c->add_flag("--json", o->json, "print the table as JSON instead of text");
  c->add_flag("--quiet", o->quiet, "no progress bar");
  reg.push_back({c, [o]() {
    const auto t0 = std::chrono::steady_clock::now();
    // Check every input before the (long) processing.
    for (const std::string& d : o->flights) {
      if (!fs::is_directory(d)) throw InputError(d + ": not a flight directory");
      for (const char* f : {"imu.csv", "gnss.csv"})
        if (!fs::exists(fs::path(d) / f)) throw InputError(d + ": no " + f + " in the flight directory");
    }
    const std::optional<ProcessingConfig> common =
        o->config.empty() ? std::nullopt : std::optional<ProcessingConfig>(read_processing_config(o->config));
    CampaignClosureTable table;
    std::vector<CampaignVariant> variants{{"none", nullptr}};
    for (const std::string& k : o->calibrations) {
      auto doc = std::make_shared<const CalibrationDocument>(read_calibration(k));
      std::string name = variant_name(*doc);
      for (int i = 2; std::any_of(variants.begin(), variants.end(),
                                  [&](const CampaignVariant& v) { return v.name == name; });
           ++i)
        name = variant_name(*doc) + "#" + std::to_string(i);
      variants.push_back({name, doc});
    }
    table.variants.clear();
    for (const CampaignVariant& v : variants) table.variants.push_back(v.name);
    ProgressBar bar("campaign", o->quiet);
    const double n = static_cast<double>(o->flights.size());
    for (std::size_t i = 0; i < o->flights.size(); ++i) {
      const fs::path dir(o->flights[i]);
      const fs::path own = dir / "config.json";
      ProcessingConfig cfg = common ? *common : fs::exists(own) ? read_processing_config(own.string())
                                                               : default_processing_config();
      if (common && fs::exists(own)) cfg.reference = read_processing_config(own.string()).reference;
      const FlightData data =
          load_flight_data((dir / "imu.csv").string(), (dir / "gnss.csv").string(), gnss_input_options(cfg));
      std::string name = dir.filename().string();
      if (name.empty()) name = dir.parent_path().filename().string();  // "DIR/"
      try {
        table.flights.push_back(process_campaign_flight(name, data, cfg, variants, [&](double f) {
          bar.update((static_cast<double>(i) + f) / n);
        }));
      } catch (const InputError& e) {
        // Which flight of the campaign (e.g. its IMU/GNSS time offset refused).
        throw InputError(dir.string() + ": " + e.what());
      }
    }
    bar.done();
    if (o->json) {
      std::cout << to_json(table).dump(2) << "\n";
    } else {
      std::cout << format_campaign_table(table);
      if (!o->quiet) {
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::cout << o->flights.size() << " flights x " << variants.size() << " variants processed in " << el
                  << " s\n";
      }
    }
    return 0;
  }});
}

}  // namespace strapgrav::cli
